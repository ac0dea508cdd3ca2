//! The state vector's layout: where each block of `x` sits for a beam of `N` links.
//!
//! `x = [p_0 … p_N, v_0 … v_N, y_m, v_m, E_diss, W_ext, y_H, v_H, F_c_max, theta_max, alpha_max,
//!      y_R, v_R, W_drive, v_cmd, c_R, t_R]`
//! — node heights and velocities (m, m/s; Eq. 6 in node form, see [`super::chain`]), the drop
//! mass height and velocity (m, m/s, [`super::cable`]), the energy dissipated so far (J) and the
//! work done on the beam by the inputs so far (J) — quadratures integrated with the motion, so
//! the energy balance is checked to integration error — the body region's height and velocity
//! (m, m/s, [`super::contact`]), and the running maxima of the contact force (N), of
//! `|theta_k|` and of `|alpha_i|` (rad), which have zero derivative and are raised by the
//! observer [`super::maxima`] after every accepted step; then the robot at the clamp (issue 18,
//! [`super::robot`]): its position and velocity (m, m/s), the drive's work so far (J), the
//! commanded speed (m/s), the time since detection (s, 0 before) and the run's clock `t_R` (s,
//! the time; it dates the detection). All six stay 0 (`t_R` too) with the robot off.
//!
//! **`kinematics = exact`** ([`super::exact`], issue 17) keeps this layout and its length: the
//! position slots `p_0 … p_N` hold its generalized coordinates `(y_l, theta_1 … theta_N)` — the
//! clamp node's height (m) and the absolute link angles (rad) — and `v_0 … v_N` their rates
//! (m/s, rad/s). Angles rather than exact node heights: they are a global chart (heights
//! degenerate where a link turns vertical) and the clamp's springs act on two of them directly.
//! The robot's block after `alpha_max` means the same in both.

/// Positions of the blocks of the state vector for `n` links.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Layout {
    /// Number of links `N`.
    pub n: usize,
}

impl Layout {
    /// Number of nodes, `N + 1`.
    pub const fn nodes(&self) -> usize {
        self.n + 1
    }
    /// Length of the state vector, `2 (N + 1) + 15`.
    pub const fn dim(&self) -> usize {
        2 * (self.n + 1) + 15
    }
    /// Index of the first node velocity `v_0`.
    pub const fn v(&self) -> usize {
        self.n + 1
    }
    /// Index of the drop-mass height `y_m`.
    pub const fn y_m(&self) -> usize {
        2 * (self.n + 1)
    }
    /// Index of the drop-mass velocity `v_m`.
    pub const fn v_m(&self) -> usize {
        self.y_m() + 1
    }
    /// Index of the dissipated energy `E_diss`.
    pub const fn e_diss(&self) -> usize {
        self.y_m() + 2
    }
    /// Index of the external work `W_ext`.
    pub const fn w_ext(&self) -> usize {
        self.y_m() + 3
    }
    /// Index of the body region's height `y_H` (after the first release's layout, unchanged).
    pub const fn y_h(&self) -> usize {
        self.y_m() + 4
    }
    /// Index of the body region's velocity `v_H` (signed, +y up).
    pub const fn v_h(&self) -> usize {
        self.y_m() + 5
    }
    /// Index of the running maximum of the contact force `F_c` (N).
    pub const fn f_c_max(&self) -> usize {
        self.y_m() + 6
    }
    /// Index of the running maximum of `|theta_k|` over the links (rad).
    pub const fn theta_max(&self) -> usize {
        self.y_m() + 7
    }
    /// Index of the running maximum of `|alpha_i|` over the joints (rad).
    pub const fn alpha_max(&self) -> usize {
        self.y_m() + 8
    }
    /// Index of the robot's position `y_R` (m, +y; 0 at t = 0), issue 18.
    pub const fn y_r(&self) -> usize {
        self.y_m() + 9
    }
    /// Index of the robot's velocity `v_R_now` (m/s, +y).
    pub const fn v_r(&self) -> usize {
        self.y_m() + 10
    }
    /// Index of the drive's work on the robot so far `W_drive` (J).
    pub const fn w_drive(&self) -> usize {
        self.y_m() + 11
    }
    /// Index of the commanded speed `v_cmd` (m/s).
    pub const fn v_cmd(&self) -> usize {
        self.y_m() + 12
    }
    /// Index of the time since detection `c_R` (s, 0 until detected).
    pub const fn c_r(&self) -> usize {
        self.y_m() + 13
    }
    /// Index of the run's clock `t_R` (s; the time when the robot is on, else 0).
    pub const fn t_r(&self) -> usize {
        self.y_m() + 14
    }
}
