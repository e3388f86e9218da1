% SYNTAX TEST "source.framescript" "rules with except and else, conditions"
person ako object with
    buriedness: range [non_buried, buried]
goal ako object;
rescueGoal ako goal;
clearGoal ako goal;
scoutGoal ako goal;

building ako object with
    scouted: range [yes, no]
    fieryness: range [unburnt, heating, burning, inferno]
    height: range number
    radius: range 0 .. 100
    goal:
        range [none, scout, douse]
        if_needed
            if true then none because building0
%           ^^ keyword.control.framescript
%              ^^^^ constant.language.boolean.framescript
%                   ^^^^ keyword.control.framescript
%                        ^^^^ - variable.other.enummember.framescript
%                             ^^^^^^^ keyword.control.framescript
%                                     ^^^^^^^^^ variable.other.constant.case.framescript
                except
%               ^^^^^^ keyword.control.framescript
                if this scouted == no
%               ^^ keyword.control.framescript
%                  ^^^^ variable.language.this.framescript
%                       ^^^^^^^ variable.other.property.framescript
%                               ^^ keyword.operator.comparison.framescript
%                                  ^^ - variable.other.property.framescript
                    then scout because building1
%                   ^^^^ keyword.control.framescript
%                        ^^^^^ - variable.other.property.framescript
%                                      ^^^^^^^^^ variable.other.constant.case.framescript
                else
%               ^^^^ keyword.control.framescript
                if this fieryness in [burning, inferno] and not this scouted = yes
%                  ^^^^ variable.language.this.framescript
%                       ^^^^^^^^^ variable.other.property.framescript
%                                 ^^ keyword.other.framescript
%                                                       ^^^ keyword.operator.logical.framescript
%                                                           ^^^ keyword.operator.logical.framescript
%                                                                    ^^^^^^^ variable.other.property.framescript
%                                                                            ^ keyword.operator.comparison.framescript
                    then douse because case_building_2
%                                      ^^^^^^^^^^^^^^^ variable.other.constant.case.framescript
                else
                if this height > 10 or this radius >= -2.5 then douse
%                                   ^^ keyword.operator.logical.framescript
%                              ^ keyword.operator.comparison.framescript
%                                ^^ constant.numeric.framescript
%                                                  ^^ keyword.operator.comparison.framescript
%                                                     ^^^^ constant.numeric.framescript
                else douse
%               ^^^^ keyword.control.framescript

commander ako object with
    goal:
        range [do_nothing, unbury, explore]
        if_needed
            if true then do_nothing
                except if exists person(P) and buried(P) then unbury(P)
%               ^^^^^^ keyword.control.framescript
%                         ^^^^^^ keyword.other.framescript
%                                ^^^^^^ entity.name.type.framescript
%                                       ^ variable.parameter.framescript
%                                              ^^^^^^ - entity.name.type.framescript
%                                                     ^ variable.parameter.framescript
%                                                             ^^^^^^ - variable.other.property.framescript
%                                                                    ^ variable.parameter.framescript
                else explore
        if_replaced
            rdr_frame([goal])

goal_order ako object with
    before(GoalA: goal, GoalB: goal):
        range [true, false]
        if_needed
            if true then false
%                        ^^^^^ constant.language.boolean.framescript
                except
                if GoalA == rescueGoal and GoalB \= clearGoal
%                  ^^^^^ variable.parameter.framescript
%                        ^^ keyword.operator.comparison.framescript
%                                          ^^^^^ variable.parameter.framescript
%                                                ^^ keyword.operator.comparison.framescript
                    then true because before(rescueGoal, scoutGoal)
%                             ^^^^^^^ keyword.control.framescript
%                                     ^^^^^^ - variable.other.constant.case.framescript
                else
                if GoalA != clearGoal and GoalB == scoutGoal
%                        ^^ keyword.operator.comparison.framescript
%                                         ^^^^^ variable.parameter.framescript
                    then true

civilian ako object with
    location:
        range [b1, b2]
    name:
        range [b1, b2]
    level:
        range number
    danger:
        range [low, high]
        if_needed
            if exists civilian(C) and location of C == this name then
%                                     ^^^^^^^^ variable.other.property.framescript
%                                              ^^ keyword.other.framescript
%                                                 ^ variable.parameter.framescript
%                                                      ^^^^ variable.language.this.framescript
%                                                           ^^^^ variable.other.property.framescript
%                                                                ^^^^ keyword.control.framescript
                high because occupied
%               ^^^^ - variable.other.property.framescript
%                            ^^^^^^^^ variable.other.constant.case.framescript
    alarm:
        range [off, on]
        if_needed
            if this level =< 3 then off
%                         ^^ keyword.operator.comparison.framescript
%                            ^ constant.numeric.framescript
            else if this level < 10 then on
%                              ^ keyword.operator.comparison.framescript
%                                ^^ constant.numeric.framescript
