//! Helpers shared by the integration tests.
#![allow(dead_code)]

pub mod located;
pub mod xml;

/// The names of the FMI 2.0 continuous states for `n` links, in the order of
/// `fmi2GetContinuousStates`: `p[0..N]`, `v[0..N]`, then the six scalar states.
pub fn state_names(n: usize) -> Vec<String> {
    (0..=n)
        .map(|k| format!("p[{k}]"))
        .chain((0..=n).map(|k| format!("v[{k}]")))
        .chain(
            [
                "y_m",
                "v_m",
                "E_diss",
                "W_ext",
                "y_H",
                "v_H_now",
                "y_R",
                "v_R_now",
                "W_drive",
                "v_cmd",
                "t_since_detect",
                "t_clock",
            ]
            .iter()
            .map(|s| s.to_string()),
        )
        .collect()
}
