//! Planning: the task level (`task`, the simulator as the search's checker), the motion
//! level (`motion_level`, with its `leg_cache`), the proof from the end that no order
//! exists (`last_bend`), the order search over one bend set (`orders`), the moves from
//! and to home (`home`), the predicted error envelope (`envelope`), the fits of each held
//! end (`fitting`), the planner and its
//! settings (`planner`) and the paper's random sets (`experiment`).

pub mod envelope;
pub mod experiment;
mod fitting;
pub mod home;
pub mod last_bend;
pub mod leg_cache;
pub mod motion_level;
pub mod orders;
pub mod planner;
mod task;

pub use task::{Step, TaskChecker, pick_and_places, regrasp_then_time};
