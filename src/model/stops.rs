//! The joints' end stops (issue 11): a one-sided spring `k_stop` beyond `|alpha_i| >
//! alpha_stop_i`, adding `k_stop (|alpha| − alpha_stop) sign(alpha)` to the joint torque
//! `M_i(alpha)` of Eq. 1. Each stop has three smooth pieces ([`StopRegime`]) and one event
//! indicator, `|alpha_i| − alpha_stop_i`, smooth near its root because `alpha_stop_i > 0`.

/// Regime of a joint's end stop: which piece of `k_stop (|alpha| − alpha_stop) sign(alpha)`
/// applies.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum StopRegime {
    /// `|alpha| ≤ alpha_stop` (or no stop): no torque.
    #[default]
    Free,
    /// `alpha > alpha_stop`: `k_stop (alpha − alpha_stop)`.
    Upper,
    /// `alpha < −alpha_stop`: `k_stop (alpha + alpha_stop)`.
    Lower,
}

/// The end stops of every joint: `alpha_stop_i` (rad, 0 = no stop) and one `k_stop` (N m/rad).
#[derive(Clone, Debug, PartialEq)]
pub struct EndStops {
    /// `alpha_stop_i` (rad), per joint (joint 1 at the clamp first); 0 = no stop.
    alpha_stop: Vec<f64>,
    /// `k_stop` (N m/rad).
    k_stop: f64,
    /// Whether any joint has a stop (so the stop passes run at all).
    any: bool,
}

impl EndStops {
    /// The stops at `alpha_stop` (rad per joint, 0 = none) with stiffness `k_stop` (N m/rad).
    pub fn new(alpha_stop: &[f64], k_stop: f64) -> EndStops {
        EndStops {
            alpha_stop: alpha_stop.to_vec(),
            k_stop,
            any: alpha_stop.iter().any(|&a| a > 0.0),
        }
    }

    /// Whether any joint has an end stop.
    #[inline]
    pub fn any(&self) -> bool {
        self.any
    }

    /// Whether joint `i` (0-based) has an end stop.
    #[inline]
    pub fn has(&self, i: usize) -> bool {
        self.alpha_stop[i] > 0.0
    }

    /// End-stop torque of joint `i` (0-based) at angle `alpha` (N m), same sign as `alpha`:
    /// `k_stop (|alpha| − alpha_stop_i) sign(alpha)` beyond the stop, else 0 (also without a
    /// stop). It adds to `M_i(alpha)` of Eq. 1; potential [`EndStops::potential`].
    #[inline]
    pub fn torque(&self, i: usize, alpha: f64) -> f64 {
        let stop = self.alpha_stop[i];
        let excess = alpha.abs() - stop;
        if stop > 0.0 && excess > 0.0 {
            self.k_stop * excess.copysign(alpha)
        } else {
            0.0
        }
    }

    /// End-stop torque of joint `i` in `regime`, continued past the stop (N m): what a frozen
    /// regime integrates; equal to [`EndStops::torque`] where the sign test gives `regime`.
    #[inline]
    pub fn torque_in(&self, regime: StopRegime, i: usize, alpha: f64) -> f64 {
        let stop = self.alpha_stop[i];
        match regime {
            StopRegime::Free => 0.0,
            StopRegime::Upper => self.k_stop * (alpha - stop),
            StopRegime::Lower => self.k_stop * (alpha + stop),
        }
    }

    /// The regime of joint `i`'s end stop at `alpha` (its sign test).
    #[inline]
    pub fn regime(&self, i: usize, alpha: f64) -> StopRegime {
        let stop = self.alpha_stop[i];
        if stop > 0.0 && alpha.abs() - stop > 0.0 {
            if alpha > 0.0 {
                StopRegime::Upper
            } else {
                StopRegime::Lower
            }
        } else {
            StopRegime::Free
        }
    }

    /// The guard of joint `i`'s `regime` at `alpha` (rad), ≥ 0 while the regime holds:
    /// `alpha_stop − |alpha|` free (1 without a stop), `alpha − alpha_stop` upper,
    /// `−alpha − alpha_stop` lower.
    #[inline]
    pub fn guard(&self, regime: StopRegime, i: usize, alpha: f64) -> f64 {
        let stop = self.alpha_stop[i];
        match regime {
            StopRegime::Free if stop > 0.0 => stop - alpha.abs(),
            StopRegime::Free => 1.0,
            StopRegime::Upper => alpha - stop,
            StopRegime::Lower => -alpha - stop,
        }
    }

    /// The switching value of joint `i`'s stop, `|alpha| − alpha_stop_i` (rad): engaged where
    /// positive.
    #[inline]
    pub fn switching_value(&self, i: usize, alpha: f64) -> f64 {
        alpha.abs() - self.alpha_stop[i]
    }

    /// Potential of joint `i`'s end stop, `½ k_stop (|alpha| − alpha_stop_i)²` beyond it (J).
    pub fn potential(&self, i: usize, alpha: f64) -> f64 {
        let stop = self.alpha_stop[i];
        let excess = alpha.abs() - stop;
        if stop > 0.0 && excess > 0.0 {
            0.5 * self.k_stop * excess * excess
        } else {
            0.0
        }
    }

    /// Tangent stiffness of joint `i`'s end stop at `alpha` (N m/rad): `k_stop` beyond it, else
    /// 0; at `alpha = ∞` the stiffness bound the stability analysis uses.
    pub fn stiffness(&self, i: usize, alpha: f64) -> f64 {
        let stop = self.alpha_stop[i];
        if stop > 0.0 && alpha.abs() > stop {
            self.k_stop
        } else {
            0.0
        }
    }
}
