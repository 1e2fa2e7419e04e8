//! Animation of any model in a web page (the `viz` feature): a [`Scene`] of shapes posed by
//! expressions of the state, compiled with the state derivative's binding, and written with a
//! [`Trajectory`](crate::integrate::Trajectory) into one self-contained HTML file.
//!
//! The page opens offline in any current browser: the scene (drawn by a small WebGL renderer of
//! symdyn's own, carried in the file, so nothing is fetched and the file stays small), play/pause, a
//! time slider, speed, orbit (drag), pan (right or shift drag) and zoom (wheel), and the time plots
//! linked to the playhead. `page.html#t=<seconds>` opens that instant, paused.
//!
//! ```
//! use symdyn::dynamics::kane;
//! use symdyn::integrate::{ExplicitRk, FixedSteps, Output};
//! use symdyn::models::cart_pole;
//! use symdyn::numeric::{MechanicalSystem, StateDerivative};
//! use symdyn::viz::{Page, Scene, page};
//!
//! let cp = cart_pole();
//! let eom = kane(&cp.model)?;
//! let sd = StateDerivative::new(&eom)?;
//! let p = sd.layout().parameters_from(&cp.parameters())?;
//! let traj = ExplicitRk::rk4()
//!     .integrate(&mut MechanicalSystem::new(&sd, &p), 0.0, &[0.0, 0.1, 0.0, 0.0], FixedSteps::new(1e-2, 100),
//!                &Output::every(1), &mut [])
//!     .map_err(|f| f.error)?;
//! let scene = Scene::from_model(&cp.model)?;
//! let written = page(&eom, &scene, &traj, &p, &|_, _| vec![0.0], &Page::default())?;
//! assert!(written.html.starts_with("<!DOCTYPE html>"));
//! assert_eq!(written.samples.len(), 101);
//! # Ok::<(), symdyn::Error>(())
//! ```

mod html;
mod mesh;
mod poses;
mod robot;
mod scene;

pub use html::{Camera, Page, Written, page, write_html};
pub use mesh::Mesh;
pub use robot::{RobotScene, resolve_mesh};
pub use scene::{Color, Geometry, Line, Scene, Shape, Trail};
