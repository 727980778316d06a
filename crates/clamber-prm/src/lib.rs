//! # clamber-prm
//!
//! Layer 3 of clamber: sampling in a stance's feasible space and in transitions, and the one-step PRM
//! planner that connects two configurations inside one stance (docs/model.md sections 5, 6 and 8).
//!
//! - [`StanceSampler`]: feasible configurations at a stance and support set; [`StanceSampler::transition`]
//!   samples the transition out of a 4-hold stance that releases a given limb (witnesses of non-empty
//!   transitions).
//! - [`prm::plan`]: a one-step motion between two configurations of one stance, as waypoints meeting
//!   docs/model.md section 6.
//! - [`Budget`]: sample or milestone counts plus an optional wall clock. Exhausting a budget answers "not
//!   found within budget" ([`Exhausted`]), never "infeasible".
//!
//! Every random choice comes from the generator passed in, so a run is reproducible from its seed.
//!
//! ```
//! use clamber_model::{Config, HoldId, HoldSpec, Robot, Stance, Terrain, TerrainSpec};
//! use clamber_prm::{Budget, StanceSampler, prm};
//! use clamber_statics::Statics;
//! use rand::SeedableRng;
//!
//! let robot = Robot::lemur2b();
//! let q = Config::new(0.0, 0.0, 0.0, [[0.3, -0.6], [-0.3, 0.6], [0.3, -0.6], [-0.3, 0.6]]);
//! let holds = (0..4)
//!     .map(|i| {
//!         let h = robot.hand_position(&q, i);
//!         HoldSpec { id: HoldId(i as u32), x: h.x, y: h.y, normal_deg: 90.0 }
//!     })
//!     .collect();
//! let terrain = Terrain::from_spec(&TerrainSpec { incline_deg: 60.0, friction: 0.5, holds }).unwrap();
//! let statics = Statics::new(robot, terrain);
//! let stance = Stance::new([Some(0), Some(1), Some(2), Some(3)]);
//! let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
//!
//! // A witness that limb 0 can let go of its hold: all hands on holds, limbs 1-3 carrying the robot.
//! let mut sampler = StanceSampler::transition(&statics, stance, 0).unwrap();
//! let witness = sampler.sample(&mut rng, &Budget::count(20_000));
//! let w = *witness.config().expect("this transition is non-empty");
//!
//! // A one-step motion inside the 4-hold stance from the start configuration to the witness.
//! let result = prm::plan(&statics, stance, &q, &w, &Default::default(), &mut rng, None).unwrap();
//! println!("{:?}: {} waypoints", result.status, result.path.len());
//! ```

pub mod budget;
pub mod headings;
pub mod prm;
pub mod reach;
mod roadmap;
pub mod sampler;
pub mod space;

pub use budget::{Budget, ClimbProgress, Exhausted, Termination};
pub use headings::HeadingSet;
pub use prm::{PrmError, PrmResult, PrmSettings, PrmStats, PrmStatus, Progress, Roadmap};
pub use reach::reach_annulus;
pub use sampler::{SampleOutcome, StanceSampler};
pub use space::{Point, StanceSpace};
