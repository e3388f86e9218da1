//! The rescue rules of LANGUAGE.md 9.2 to 9.5, embedded with `frames!`: checked when this
//! crate builds, compiled to plain Rust, nothing parsed at run time. Each knowledge base gets
//! its own module, since each declares its own `Frame` enum.

/// LANGUAGE.md 9.2, written inline.
pub mod humans {
    framescript_macros::frames! {
        human ako object with
            type:
                range [agent, civilian]
            buriedness:
                range [non_buried, buried]
            health:
                range [dead, critical, injured, healthy]
            goal:
                range [none, unbury]
                if_needed
                    if true then none because case0
                        except
                        if this buriedness == buried then
                            unbury because case_brigade_1
                if_replaced
                    rdr_frame([buriedness])
    }
}

/// LANGUAGE.md 9.3, from the golden file.
pub mod buildings {
    framescript_macros::frames!(file = "../../tests/golden/buildings.fs");
}

/// LANGUAGE.md 9.4, inline, after training on the second map.
pub mod roads {
    framescript_macros::frames! {
        road ako object with
            requested:
                range [yes, no]
            blocked:
                range [yes, no]
            has_civilians:
                range [yes, no]
            goal:
                range [none, unblock]
                if_needed
                    if true then none because road0
                        except
                        if this requested == yes and this blocked == yes
                            then unblock because case_road_1
                        else
                        if this has_civilians == yes and this blocked == yes
                            then unblock because case_road_2
    }
}

/// LANGUAGE.md 9.5, from the golden file (the published text indents with tabs).
pub mod goal_order {
    framescript_macros::frames!(file = "../../tests/golden/goal_order.fs");
}

/// `exists` over the world: a commander is alerted while some person is buried (LANGUAGE.md
/// 9.1 with a conclusion that names no instance).
pub mod commanders {
    framescript_macros::frames! {
        person ako object with
            buriedness:
                range [non_buried, buried]
        human ako person with
            health:
                range [dead, critical, injured, healthy]
        commander ako object with
            alarm:
                range [quiet, alert]
                if_needed
                    if true then quiet
                        except if exists human(P) and buried(P) and health of P != dead then alert
    }
}

/// LANGUAGE.md 9.1 and 9.2 as the golden file has them: the commander's goal names the buried
/// person that `exists` found.
pub mod rescue_goals {
    framescript_macros::frames!(file = "../../tests/golden/rescue_goals.fs");
}

/// Slots that hold names (a reference to an instance, untyped text) are read as `&str`, so
/// that deciding allocates nothing.
pub mod dispatch {
    framescript_macros::frames! {
        building ako object;
        brigade ako object with
            target:
                range building
            call_sign:
                default "engine"
            goal:
                range [wait, douse]
                if_needed
                    if this target == station_b then douse
                    else wait
        frame(station_b, [building], []);
    }
}

/// Following references through the world: an ambulance's goal reads the buriedness of the
/// human it is assigned to (`buriedness of this patient`), and its `next` slot is the buried
/// human that `exists` finds (a bare variable as the conclusion).
pub mod ambulances {
    framescript_macros::frames! {
        human ako object with
            buriedness:
                range [non_buried, buried]
            health:
                range [dead, critical, injured, healthy]
        ambulance ako object with
            patient:
                range human
            goal:
                range [idle, unbury, carry]
                if_needed
                    if true then idle
                        except
                        if buriedness of this patient == buried then unbury
                        else
                        if health of this patient in [critical, injured] then carry
            next:
                range human
                if_needed
                    if exists human(P) and buried(P) and P != this patient then P
    }
}
