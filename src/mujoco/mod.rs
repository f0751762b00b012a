//! MuJoCo, the physics that judges the learner: [`mjcf`] writes the MJCF from the same URDF as
//! our model, [`sim`] wraps the simulator; the checks of our dynamics against MuJoCo, finite
//! differences and closed forms ([`checks`]), of the compiled MJCF against our model
//! ([`agreement`]), of MuJoCo's physics ([`physics`]), and the suite `validate` prints ([`suite`]);
//! what a 3D viewer draws of the model, its bodies, geoms and body poses ([`scene`]).
//!
//! Owns: everything that touches MuJoCo 3.17 (mujoco-rs). Uses: `robot`, `error`.
pub mod agreement;
pub mod checks;
pub mod mjcf;
pub mod physics;
pub mod scene;
pub mod sim;
pub mod suite;
