% SYNTAX TEST "source.framescript" "instances and cornerstone cases"
human ako object with
    buriedness: range [non_buried, buried]
    health: range [dead, critical, injured, healthy]
    type: range [agent, civilian]
cylinder ako object with
    height: range number
    radius: range number
    label:
rescuer ako object;
person ako object with
    friend: range person
    injuries: range [burn, cut] multivalued true
goal_order ako object;
rescueGoal ako object;

frame(human_937073426, [human], [buriedness: buried]);
% <----- keyword.other.framescript
%    ^ punctuation.section.parens.begin.framescript
%     ^^^^^^^^^^^^^^^ entity.name.variable.instance.framescript
%                       ^^^^^ entity.name.type.framescript
%                                ^^^^^^^^^^ variable.other.property.framescript
%                                            ^^^^^^ - variable.other.property.framescript
%                                                   ^ punctuation.section.parens.end.framescript
%                                                    ^ punctuation.terminator.framescript
case(case_brigade_1, [human], [buriedness: buried, health: injured, type: agent]);
% <---- keyword.other.framescript
%    ^^^^^^^^^^^^^^ variable.other.constant.case.framescript
%                     ^^^^^ entity.name.type.framescript
%                              ^^^^^^^^^^ variable.other.property.framescript
%                                                  ^^^^^^ variable.other.property.framescript
%                                                                   ^^^^ variable.other.property.framescript
%                                                                         ^^^^^ - variable.other.property.framescript
frame(cyl_1, [cylinder], [height: 12, radius: -0.5, label: "a \"big\" one"]);
%     ^^^^^ entity.name.variable.instance.framescript
%             ^^^^^^^^ entity.name.type.framescript
%                         ^^^^^^ variable.other.property.framescript
%                                 ^^ constant.numeric.framescript
%                                     ^^^^^^ variable.other.property.framescript
%                                             ^^^^ constant.numeric.framescript
%                                                          ^^^^^^^^^^^^^^^ string.quoted.double.framescript
%                                                             ^^ string.quoted.double.framescript constant.character.escape.framescript
frame(p1, [person, rescuer], [friend: p2, injuries: [burn, cut]]);
%     ^^ entity.name.variable.instance.framescript
%          ^^^^^^ entity.name.type.framescript
%                  ^^^^^^^ entity.name.type.framescript
%                             ^^^^^^ variable.other.property.framescript
%                                     ^^ - entity.name.variable.instance.framescript
%                                         ^^^^^^^^ variable.other.property.framescript
%                                                    ^^^^ - variable.other.property.framescript
frame(p2, [person], [friend: p1]);
%     ^^ entity.name.variable.instance.framescript
frame(order, [goal_order]);
%     ^^^^^ entity.name.variable.instance.framescript
%             ^^^^^^^^^^ entity.name.type.framescript
frame(g1, [rescueGoal], []); % a goal
%     ^^ entity.name.variable.instance.framescript
%          ^^^^^^^^^^ entity.name.type.framescript
%                            ^^^^^^^^ comment.line.percentage.framescript
