//! The robot arm: Universal Robots e-series kinematics from their published DH tables,
//! forward kinematics of every link frame and the closed-form 8-branch inverse
//! kinematics (Hawkins' method for the UR's parallel-axis geometry).

mod arm;
mod ik;

pub use arm::{Arm, Dh, JointLimits, Joints};
pub use ik::{IkSolutions, wrap_to_pi};
