//! The model's discrete mode: which smooth piece of each piecewise law applies (the cable's
//! regime, the contact's, each end stop's), and its switching functions ([`Switch`]).
//!
//! An integrator freezes the mode over each smooth piece (`locate_events`, Model Exchange); the
//! laws' sign tests give the mode at a state ([`super::chain::Chain::regimes_at`]) and their
//! guards, the exact inequalities of those tests, say when it must change
//! ([`super::chain::Chain::guards`]).

use super::cable::CableRegime;
use super::robot::RobotRegime;
use super::stops::StopRegime;

/// The regimes of every piecewise law of the model, the discrete mode that event location
/// freezes over each smooth piece ([`super::rhs::SwitchedSystem`]).
///
/// **Extension point.** A new piecewise element adds, in the same way as the cable: its own
/// module with its law, its regime type, its sign test, its guards and its law continued past
/// its switches (see [`super::cable`], [`super::contact`], [`super::stops`]); a field here;
/// one line each in [`super::chain::Chain::regimes_at`], [`super::chain::Chain::guards`],
/// [`super::chain::Chain::guard_count`] and [`super::chain::Chain::derivative_in`].
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Regimes {
    /// The impactor's cable (`Slack` without the impactor).
    pub cable: CableRegime,
    /// The body region's contact spring: compressed (`y_tip − y_H > 0`) or not.
    pub contact: bool,
    /// Each joint's end stop (empty when no joint has one), joint 1 first.
    pub stops: Vec<StopRegime>,
    /// The robot's phase and drive clip (issue 18; the default without the robot).
    pub robot: RobotRegime,
}

/// A switching function of the model: where the right-hand side has a kink, for an event
/// locator. The model switches where its value crosses zero; it is smooth near that root.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Switch {
    /// The body region's contact spring: `delta = y_tip − y_H` (m); in contact for `delta > 0`.
    Contact,
    /// The end stop of joint `i` (0-based, joint 1 at the clamp): `|alpha_i| − alpha_stop_i`
    /// (rad); engaged for positive values. Smooth near its root because `alpha_stop_i > 0`.
    Stop(usize),
}
