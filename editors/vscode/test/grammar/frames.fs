% SYNTAX TEST "source.framescript" "frames, slots and facets"
person ako object;
goal ako object;
rescuer ako object;

human ako object with
% <----- entity.name.type.framescript
%     ^^^ keyword.other.framescript
%         ^^^^^^ entity.other.inherited-class.framescript
%                ^^^^ keyword.other.framescript
    type:
%   ^^^^ variable.other.property.framescript
%       ^ punctuation.separator.key-value.framescript
        range [agent, civilian]
%       ^^^^^ keyword.other.facet.framescript
%             ^ punctuation.section.brackets.begin.framescript
%              ^^^^^ variable.other.enummember.framescript
%                   ^ punctuation.separator.comma.framescript
%                     ^^^^^^^^ variable.other.enummember.framescript
%                             ^ punctuation.section.brackets.end.framescript
    buriedness: range [non_buried, buried]
%   ^^^^^^^^^^ variable.other.property.framescript
%               ^^^^^ keyword.other.facet.framescript
%                      ^^^^^^^^^^ variable.other.enummember.framescript
%                                  ^^^^^^ variable.other.enummember.framescript
    flag:
%   ^^^^ variable.other.property.framescript
        range [true, false]
%              ^^^^ constant.language.boolean.framescript
%                    ^^^^^ constant.language.boolean.framescript
        default false
%       ^^^^^^^ keyword.other.facet.framescript
%               ^^^^^ constant.language.boolean.framescript
    height:
%   ^^^^^^ variable.other.property.framescript
        range number
%       ^^^^^ keyword.other.facet.framescript
%             ^^^^^^ support.type.primitive.framescript
        help "height must be a positive number"
%       ^^^^ keyword.other.facet.framescript
%            ^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^^ string.quoted.double.framescript
    floors:
        range integer
%             ^^^^^^^ support.type.primitive.framescript
        default 3
%       ^^^^^^^ keyword.other.facet.framescript
%               ^ constant.numeric.framescript
    radius:
        range 0 .. 1000
%       ^^^^^ keyword.other.facet.framescript
%             ^ constant.numeric.framescript
%               ^^ keyword.operator.range.framescript
%                  ^^^^ constant.numeric.framescript
    friend:
        range person
%       ^^^^^ keyword.other.facet.framescript
%             ^^^^^^ entity.name.type.framescript
    size:
        range [small, large]
        if_needed
%       ^^^^^^^^^ keyword.other.facet.framescript
%       ^^^^^^^^^ - keyword.control.framescript
            if true then small because cyl0
%           ^^ keyword.control.framescript
%              ^^^^ constant.language.boolean.framescript
%                   ^^^^ keyword.control.framescript
%                              ^^^^^^^ keyword.control.framescript
%                                      ^^^^ variable.other.constant.case.framescript
%                                         ^ - constant.numeric.framescript
        cache true
%       ^^^^^ keyword.other.facet.framescript
%             ^^^^ constant.language.boolean.framescript
    injuries:
        range [burn, cut]
        multivalued true
%       ^^^^^^^^^^^ keyword.other.facet.framescript
        if_new print(new_value)
%       ^^^^^^ keyword.other.facet.framescript
%              ^^^^^ support.function.builtin.framescript
        if_added print(new_value)
%       ^^^^^^^^ keyword.other.facet.framescript
        if_removed print(old_value)
%       ^^^^^^^^^^ keyword.other.facet.framescript
        if_replaced
%       ^^^^^^^^^^^ keyword.other.facet.framescript
            rdr_frame([buriedness])
%           ^^^^^^^^^ support.function.builtin.framescript

rescueGoal ako goal;
% <---------- entity.name.type.framescript
%          ^^^ keyword.other.framescript
%              ^^^^ entity.other.inherited-class.framescript
%                  ^ punctuation.terminator.framescript
medic ako human, rescuer with
% <----- entity.name.type.framescript
%         ^^^^^ entity.other.inherited-class.framescript
%              ^ punctuation.separator.comma.framescript
%                ^^^^^^^ entity.other.inherited-class.framescript
%                        ^^^^ keyword.other.framescript
scout ako [human, rescuer];
% <----- entity.name.type.framescript
%         ^ meta.frame.declaration.framescript punctuation.section.brackets.begin.framescript
%          ^^^^^ entity.other.inherited-class.framescript
%                 ^^^^^^^ entity.other.inherited-class.framescript
%                         ^ punctuation.terminator.framescript

goal_order ako object with
% <---------- entity.name.type.framescript
    before(GoalA: goal, GoalB: goal):
%   ^^^^^^ variable.other.property.framescript
%         ^ punctuation.section.parens.begin.framescript
%          ^^^^^ variable.parameter.framescript
%                 ^^^^ entity.name.type.framescript
%                       ^^^^^ variable.parameter.framescript
%                              ^^^^ entity.name.type.framescript
%                                  ^ punctuation.section.parens.end.framescript
%                                  ^^ meta.definition.slot.framescript
        range [true, false]
