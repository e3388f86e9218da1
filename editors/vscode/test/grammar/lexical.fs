% SYNTAX TEST "source.framescript" "comments, strings, numbers, operators and variables"
% a line comment: if then ako "not a string"
% <- comment.line.percentage.framescript punctuation.definition.comment.framescript
% ^^^^^^^^^^^^^^ comment.line.percentage.framescript
%                 ^^ comment.line.percentage.framescript
%                             ^^^^^^^^^^^^^^ - string.quoted.double.framescript
/* a block comment
% <-- comment.block.framescript punctuation.definition.comment.begin.framescript
%  ^^^^^^^^^^^^^^^ comment.block.framescript
   over lines: with ako 12 */ human ako object;
%  ^^^^^^^^^^^^^^^^^^^^^^^ comment.block.framescript
%                          ^^ comment.block.framescript punctuation.definition.comment.end.framescript
%                             ^^^^^ entity.name.type.framescript
%                                   ^^^ keyword.other.framescript
thing ako object with % the thing
% <----- entity.name.type.framescript
%                     ^^^^^^^^^^^ comment.line.percentage.framescript
    note:
        range [a, b]
        help "50% done, /* no comment */ \\ ok"
%            ^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^ string.quoted.double.framescript
%               ^ - comment.line.percentage.framescript
%                       ^^ - comment.block.framescript
%                                        ^^ constant.character.escape.framescript
    level:
        range -10 .. +10.25
%             ^^^ constant.numeric.framescript
%                 ^^ keyword.operator.range.framescript
%                    ^^^^^^ constant.numeric.framescript
    tight:
        range 0..10
%             ^ constant.numeric.framescript
%              ^^ keyword.operator.range.framescript
%                ^^ constant.numeric.framescript
    tag:
        range [case0, not_this]
%              ^^^^^ variable.other.enummember.framescript
%                  ^ - constant.numeric.framescript
    mark:
        range [a1, b_2, order_in]
%              ^^ variable.other.enummember.framescript
%               ^ - constant.numeric.framescript
%                  ^^^ variable.other.enummember.framescript
        if_needed
            if this level == 1 and this level != 2 and this level \= 3 and this level < 4 then a1
%                         ^^ keyword.operator.comparison.framescript
%                                             ^^ keyword.operator.comparison.framescript
%                                                                 ^^ keyword.operator.comparison.framescript
%                                                                                     ^ keyword.operator.comparison.framescript
            else if this level <= 5 and this level =< 6 and this level > 0 and this level >= 0 then a1
%                              ^^ keyword.operator.comparison.framescript
%                                                  ^^ keyword.operator.comparison.framescript
%                                                                      ^ keyword.operator.comparison.framescript
%                                                                                         ^^ keyword.operator.comparison.framescript
            else if exists thing(_) and exists thing(_Any) and exists thing(GoalA) then b_2 /* inline */
%                                ^ variable.parameter.framescript
%                                                    ^^^^ variable.parameter.framescript
%                                                                           ^^^^^ variable.parameter.framescript
%                                                                                           ^^^^^^^^^^^^ comment.block.framescript
            else if this tag == case0 or this tag == not_this and this tight == 7 then order_in
%                                   ^ - constant.numeric.framescript
%                               ^^^^ - keyword.other.framescript
%                                                        ^^^^ - variable.language.this.framescript
%                                                                                      ^^ - keyword.operator.logical.framescript
%                                                                                            ^^ - keyword.other.framescript
%                                     ^^ keyword.operator.logical.framescript
