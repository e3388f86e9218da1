//! The simulator's constants that the RCRS configs do not hold, or hold for a model this
//! simulator simplifies. Every value here is a documented choice; the values that RCRS configs
//! do hold come from [`Settings`](crate::Settings).

/// Fire, movement and score constants.
#[derive(Debug, Clone, PartialEq)]
pub struct Params {
    /// Path length an agent covers per step, mm, walking from area centroid to area centroid.
    /// RCRS's traffic simulator moves agents along lanes inside areas; here one step of 80 m
    /// crosses the test city in about two steps and a Kobe-sized city in about twenty.
    pub move_distance: u32,
    /// A road cannot be walked through while its debris covers this share of its area or more.
    /// RCRS agents squeeze through the gaps between blockade polygons; here a road stays
    /// passable while a lane is left.
    pub impassable_share: f64,
    /// Energy of a building's contents per m² of floor, by material (wood, steel, concrete):
    /// `resq-fire.<material>_energy`.
    pub energy: [f64; 3],
    /// Heat capacity per m² of floor, by material: `resq-fire.<material>_capacity`.
    pub capacity: [f64; 3],
    /// Share of its initial fuel a fully burning building consumes per step, by material
    /// (`resq-fire.<material>_speed`): at 0.05 a building burns out in about 20 steps at full
    /// heat, longer while it heats up.
    pub burn_speed: [f64; 3],
    /// Share of a building's heat above the ambient temperature kept from one step to the next
    /// (`resq-fire.energy_loss`); the rest is lost to the air.
    pub heat_kept: f64,
    /// The air's temperature, °C.
    pub ambient: f64,
    /// Energy a burning building radiates per step, per m² of floor and per °C above ambient
    /// (`resq-fire.radiation_coefficient`).
    pub radiation: f64,
    /// Radiation reaches a building fully within this gap (mm, between the buildings'
    /// footprints, approximated by circles of the same area) and falls with the square of the
    /// gap beyond it.
    pub radiation_near: f64,
    /// No radiation beyond this gap, mm.
    pub radiation_far: f64,
    /// Energy one unit of water takes from a building (`resq-fire.water_thermal_capacity`).
    pub water_cooling: f64,
    /// Weights of the fieryness levels 0..=8 in the building part of the score (`score.cfg`:
    /// unburnt 1, heating 0.66, burning 0.33, inferno 0, water damage 0.9, minor 0.75, moderate
    /// 0.5, severe 0.25, burnt out 0).
    pub fieryness_weight: [f64; 9],
    /// Steps between the full copies of the world that history keeps (the steps between are
    /// replayed from their actions).
    pub keyframe_interval: u32,
}

impl Default for Params {
    fn default() -> Params {
        Params {
            move_distance: 80_000,
            impassable_share: 0.5,
            energy: [2400.0, 800.0, 350.0],
            capacity: [1.1, 1.0, 1.5],
            burn_speed: [0.05, 0.05, 0.05],
            heat_kept: 0.86,
            ambient: 20.0,
            radiation: 0.011,
            radiation_near: 6_000.0,
            radiation_far: 30_000.0,
            water_cooling: 20.0,
            fieryness_weight: [1.0, 0.66, 0.33, 0.0, 0.9, 0.75, 0.5, 0.25, 0.0],
            keyframe_interval: 16,
        }
    }
}
