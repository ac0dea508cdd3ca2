//! The FMI 3.0 view of the one table of variables ([`crate::variables::FAMILIES`]): one FMI 3.0
//! variable per family — a scalar, or an array of `N` (per link) or `N − 1` (per joint)
//! elements — plus what FMI 3.0 itself needs. Nothing here lists variables: every family of the
//! table appears, with its name, unit, start values and causality, so a family added to the
//! table appears in the FMI 3.0 description and its getters and setters without a change here.
//!
//! Mapping (the choices FMI 3.0 forces are marked *forced*):
//! - value reference: the family's index in `FAMILIES` (stable for every `N`: `time` is 0,
//!   `N` is 1), so the FMI 3.0 description does not grow with `N`;
//! - type: `Real` → `Float64`, `Integer` → `Int32`, `Boolean` → `Boolean`; the family `N`
//!   becomes the `UInt64` structural parameter (*forced*: a `<Dimension>` must reference a
//!   `UInt64` structural parameter or constant);
//! - `N_joints` = `N − 1`, the length of the per-joint arrays, is a second `UInt64` structural
//!   parameter with value reference [`N_JOINTS_VR`] that follows `N` (*forced*: a `<Dimension>`
//!   names a variable, not an expression such as `N − 1`); likewise `N_nodes` = `N + 1`, the
//!   length of the per-node arrays (the Model Exchange states `p`, `v` and their derivatives),
//!   with value reference [`N_NODES_VR`];
//! - `z`, the `N + 4` event indicators of Model Exchange (the layout of
//!   `Chain::event_indicators`), is an FMI 3.0 variable of its own with value reference
//!   [`Z_VR`], sized by a fourth structural parameter `N_indicators` = `N + 4`
//!   ([`N_INDICATORS_VR`]) (*forced*: an `<EventIndicator>` names a variable); it is not in the
//!   shared table, so the FMI 2.0 description (which counts its indicators) does not change;
//! - variability: as in the table, except that a non-Real `continuous` family is `discrete`
//!   (*forced*: only floats may be continuous in FMI 3.0);
//! - `N` (an output constant in FMI 2.0, where a constant parameter is illegal) is a
//!   `structuralParameter`, `fixed`, `initial="exact"`.

use crate::model::params::{DEFAULT_LINKS, MAX_LINKS};
use crate::variables::{
    state_dependencies, Causality, Family, Initial, Shape, Table, Var, VarType, Variability,
    FAMILIES,
};

/// Value reference of `N_joints`, outside the family indices (the table has far fewer than
/// 1000 families; a test checks it).
pub const N_JOINTS_VR: u32 = 1000;

/// Value reference of `N_nodes`, outside the family indices like [`N_JOINTS_VR`].
pub const N_NODES_VR: u32 = 1001;

/// Value reference of `N_indicators` = `N + 4`, the length of `z`.
pub const N_INDICATORS_VR: u32 = 1002;

/// Value reference of `z`, the event indicators (Model Exchange).
pub const Z_VR: u32 = 1003;

/// Largest `N` an FMI 3.0 instance may be configured with: the model's own bound
/// ([`MAX_LINKS`], also the C API's). The FMI 3.0 description does not grow with `N`, so only
/// memory and time bound it. Measured through FMPy on the loaded 2-core build machine with
/// `g = 0` (MODEL.md's gravity bends a beam of ~1000 links beyond the small-angle model): at
/// N = 10^6, 227 MB resident, setting `N` 16 s (the defaults' RK4 stability analysis), leaving
/// Initialization Mode 31 s, one step of 1e-7 s 32 s; at N = 10^5, 55 MB, 2 s, 2 s, 0.2 s. A
/// step beyond [`crate::integrate::MAX_STEP_WORK`] (about a minute) is refused with the
/// largest step that fits, so no N makes the host hang; beyond 10^6 the start alone would
/// approach minutes.
pub const MAX_FMI3_LINKS: usize = MAX_LINKS;

/// FMI 3.0 type of a variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Type3 {
    /// `fmi3Float64`.
    Float64,
    /// `fmi3Int32`.
    Int32,
    /// `fmi3UInt64` (the structural parameters).
    UInt64,
    /// `fmi3Boolean`.
    Boolean,
    /// An Enumeration (`kinematics`), accessed through `fmi3Get/SetInt64`.
    Enumeration,
}

impl Type3 {
    /// XML element name (`Float64`, ...), also the `fmi3Get*`/`fmi3Set*` suffix.
    pub fn name(self) -> &'static str {
        match self {
            Type3::Float64 => "Float64",
            Type3::Int32 => "Int32",
            Type3::UInt64 => "UInt64",
            Type3::Boolean => "Boolean",
            Type3::Enumeration => "Enumeration",
        }
    }
}

/// What an FMI 3.0 variable is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Kind3 {
    /// A family of the table (for `N`, the structural parameter).
    Family(&'static Family),
    /// `N_joints = N − 1`.
    NJoints,
    /// `N_nodes = N + 1`.
    NNodes,
    /// `N_indicators = N + 4`.
    NIndicators,
    /// `z`: the `N + 4` event indicators.
    EventIndicators,
}

/// One FMI 3.0 variable: a family of the table, `N_joints` or `N_nodes`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Variable3 {
    /// Value reference.
    pub vr: u32,
    /// What it is.
    pub kind: Kind3,
}

impl Variable3 {
    /// Its family, if it is one (every variable but `N_joints`, `N_nodes`, `N_indicators`,
    /// `z`).
    pub fn family(&self) -> Option<&'static Family> {
        match self.kind {
            Kind3::Family(f) => Some(f),
            _ => None,
        }
    }

    /// Whether it is `z`, the event indicators.
    pub fn is_event_indicators(&self) -> bool {
        self.kind == Kind3::EventIndicators
    }

    /// Whether it is a structural parameter (`N`, `N_joints`, `N_nodes`, `N_indicators`).
    pub fn is_structural(&self) -> bool {
        match self.kind {
            Kind3::Family(f) => f.var == Var::N,
            Kind3::NJoints | Kind3::NNodes | Kind3::NIndicators => true,
            Kind3::EventIndicators => false,
        }
    }

    /// The value of a structural parameter for `n` links (`N`, `N − 1`, `N + 1`), `None` for
    /// any other variable.
    pub fn structural_value(&self, n: usize) -> Option<usize> {
        match self.kind {
            Kind3::Family(f) if f.var == Var::N => Some(n),
            Kind3::Family(_) | Kind3::EventIndicators => None,
            Kind3::NJoints => Some(n - 1),
            Kind3::NNodes => Some(n + 1),
            Kind3::NIndicators => Some(n + 4),
        }
    }

    /// Whether it is an output (`N`, an output constant in FMI 2.0, is not: it is structural).
    pub fn is_output(&self) -> bool {
        !self.is_structural()
            && self
                .family()
                .is_some_and(|f| f.causality == Causality::Output)
    }

    /// Its name (arrays carry no index).
    pub fn name(&self) -> &'static str {
        match self.kind {
            Kind3::Family(f) => f.name,
            Kind3::NJoints => "N_joints",
            Kind3::NNodes => "N_nodes",
            Kind3::NIndicators => "N_indicators",
            Kind3::EventIndicators => "z",
        }
    }

    /// Its description; an indexed family's `{i}` reads `i`.
    pub fn description(&self) -> String {
        match self.kind {
            Kind3::Family(f) if f.var == Var::N => format!(
                "Number of links N of the beam (N - 1 preloaded joints); a structural parameter: \
                 set it in Configuration Mode, then every array has its new length and the \
                 defaults for that N (2 <= N <= {MAX_FMI3_LINKS})"
            ),
            Kind3::Family(f) => f.description.replace("{i}", "i"),
            Kind3::NJoints => "Number of joints N - 1, the length of the per-joint arrays; \
                               follows N (setting it to anything but N - 1 is an error)"
                .to_string(),
            Kind3::NNodes => "Number of nodes N + 1, the length of the per-node arrays (the \
                              continuous states p, v and their derivatives); follows N (setting \
                              it to anything but N + 1 is an error)"
                .to_string(),
            Kind3::NIndicators => "Number of event indicators N + 4, the length of z; follows \
                                   N (setting it to anything but N + 4 is an error)"
                .to_string(),
            Kind3::EventIndicators => "Event indicators of Model Exchange: z[1], z[2] the \
                                       impactor cable's (slack/taut, force clipped), z[3] the \
                                       body region's contact, z[3 + i] joint i's end stop; 1 for \
                                       a law that is off; each >= 0 while the mode holds"
                .to_string(),
        }
    }

    /// FMI 3.0 type.
    pub fn ty(&self) -> Type3 {
        if self.is_structural() {
            return Type3::UInt64;
        }
        if self.is_event_indicators() {
            return Type3::Float64;
        }
        match self.family().map(|f| f.ty) {
            Some(VarType::Real) => Type3::Float64,
            Some(VarType::Integer) => Type3::Int32,
            Some(VarType::Enumeration) => Type3::Enumeration,
            _ => Type3::Boolean,
        }
    }

    /// FMI 3.0 causality.
    pub fn causality(&self) -> &'static str {
        if self.is_structural() {
            return "structuralParameter";
        }
        if self.is_event_indicators() {
            return "local";
        }
        match self.family().map(|f| f.causality) {
            Some(Causality::Independent) => "independent",
            Some(Causality::Parameter) => "parameter",
            Some(Causality::CalculatedParameter) => "calculatedParameter",
            Some(Causality::Input) => "input",
            Some(Causality::Local) => "local",
            _ => "output",
        }
    }

    /// FMI 3.0 variability.
    pub fn variability(&self) -> &'static str {
        if self.is_structural() {
            return "fixed";
        }
        if self.is_event_indicators() {
            return "continuous";
        }
        let f = self.family().expect("every other variable is a family");
        match f.variability {
            Variability::Constant => "constant",
            Variability::Fixed => "fixed",
            Variability::Continuous if f.ty == VarType::Real => "continuous",
            Variability::Continuous => "discrete",
        }
    }

    /// FMI 3.0 `initial`, where the standard allows one.
    pub fn initial(&self) -> Option<&'static str> {
        if self.is_structural() {
            return Some("exact");
        }
        if self.is_event_indicators() {
            return Some("calculated");
        }
        self.family()?.initial.map(|i| match i {
            Initial::Exact => "exact",
            Initial::Calculated => "calculated",
        })
    }

    /// Whether a `start` attribute is written (initial exact, inputs, constants).
    pub fn has_start(&self) -> bool {
        self.is_structural() || self.family().is_some_and(Family::has_start)
    }

    /// Its shape: scalar, or an array of `N`, `N − 1` or `N + 1` (`z`, of `N + 4`, has no
    /// table shape: `None`).
    pub fn shape(&self) -> Option<Shape> {
        match self.kind {
            Kind3::Family(f) => Some(f.shape),
            Kind3::NJoints | Kind3::NNodes | Kind3::NIndicators => Some(Shape::Scalar),
            Kind3::EventIndicators => None,
        }
    }

    /// Its size as a formula: "scalar", "N", "N - 1", "N + 1", "N + 4".
    pub fn size_formula(&self) -> &'static str {
        match self.shape() {
            Some(Shape::Scalar) => "scalar",
            Some(Shape::PerLink) => "N",
            Some(Shape::PerJoint) => "N - 1",
            Some(Shape::PerNode) => "N + 1",
            None => "N + 4",
        }
    }

    /// Number of values for `n` links (1 for a scalar).
    pub fn count(&self, n: usize) -> usize {
        self.shape().map_or(n + 4, |s| s.count(n))
    }

    /// Value reference of the structural parameter that holds the array's length, if an array.
    pub fn dimension(&self) -> Option<u32> {
        let Some(shape) = self.shape() else {
            return Some(N_INDICATORS_VR);
        };
        match shape {
            Shape::Scalar => None,
            Shape::PerLink => Some(vr_of(Var::N)),
            Shape::PerJoint => Some(N_JOINTS_VR),
            Shape::PerNode => Some(N_NODES_VR),
        }
    }

    /// The FMI 3.0 element indices of its values: `[0]` for a scalar, `1..=count` for an array
    /// (FMI 3.0 `fmi3GetVariableDependencies` numbers array elements from 1, a scalar as 0).
    pub fn element_indices(&self, n: usize) -> std::ops::RangeInclusive<usize> {
        match self.shape() {
            Some(Shape::Scalar) => 0..=0,
            _ => 1..=self.count(n),
        }
    }
}

/// FMI 3.0 value reference of family `var`: its index in [`FAMILIES`].
pub fn vr_of(var: Var) -> u32 {
    FAMILIES
        .iter()
        .position(|f| f.var == var)
        .expect("every Var has a family") as u32
}

/// Every FMI 3.0 variable, in `ModelVariables` order: the families in table order, `N_joints`,
/// `N_nodes` and `N_indicators` right after `N`, `z` last.
pub fn all() -> Vec<Variable3> {
    let mut out = Vec::with_capacity(FAMILIES.len() + 4);
    for (i, f) in FAMILIES.iter().enumerate() {
        out.push(Variable3 {
            vr: i as u32,
            kind: Kind3::Family(f),
        });
        if f.var == Var::N {
            out.push(Variable3 {
                vr: N_JOINTS_VR,
                kind: Kind3::NJoints,
            });
            out.push(Variable3 {
                vr: N_NODES_VR,
                kind: Kind3::NNodes,
            });
            out.push(Variable3 {
                vr: N_INDICATORS_VR,
                kind: Kind3::NIndicators,
            });
        }
    }
    out.push(Variable3 {
        vr: Z_VR,
        kind: Kind3::EventIndicators,
    });
    out
}

/// The FMI 3.0 variable with value reference `vr`.
pub fn by_vr(vr: u32) -> Option<Variable3> {
    if vr == N_JOINTS_VR {
        return Some(Variable3 {
            vr,
            kind: Kind3::NJoints,
        });
    }
    if vr == N_NODES_VR {
        return Some(Variable3 {
            vr,
            kind: Kind3::NNodes,
        });
    }
    if vr == N_INDICATORS_VR {
        return Some(Variable3 {
            vr,
            kind: Kind3::NIndicators,
        });
    }
    if vr == Z_VR {
        return Some(Variable3 {
            vr,
            kind: Kind3::EventIndicators,
        });
    }
    FAMILIES.get(vr as usize).map(|f| Variable3 {
        vr,
        kind: Kind3::Family(f),
    })
}

/// The inputs, in value-reference order (the knowns of the outputs' dependencies).
pub fn inputs() -> impl Iterator<Item = Variable3> {
    all()
        .into_iter()
        .filter(|v| v.family().is_some_and(|f| f.causality == Causality::Input))
}

/// The most `(element, known)` pairs [`output_dependencies`] lists for one output: enough for
/// every output at `N` = 10^6 but `y_exact` (whose element `k` depends on the first `k + 1`
/// node heights, N²/2 pairs in all), so that no request makes the FMU allocate gigabytes or
/// count for minutes.
pub const MAX_DEPENDENCY_PAIRS: usize = 1 << 22;

/// The dependencies of output `v` for `n` links, per element, as `(element of v, known vr,
/// element of the known)` (elements 1-based for arrays, 0 for scalars): for each element, every
/// element of each input its family names as direct feedthrough (`Family::feedthrough`), then
/// the continuous states it is computed from — the knowns of Model Exchange, and the same
/// states FMI 2.0's `<Unknown dependencies>` names ([`crate::variables::state_dependencies`]),
/// element by element. An output of neither (a running maximum, a constant) depends on none.
/// `Err(count)` when there are more than [`MAX_DEPENDENCY_PAIRS`] (`count` the pairs found
/// before giving up).
pub fn output_dependencies(v: &Variable3, n: usize) -> Result<Vec<(usize, u32, usize)>, usize> {
    let Some(f) = v.family().filter(|_| v.is_output()) else {
        return Ok(Vec::new());
    };
    let table = Table::new(n);
    let mut out = Vec::new();
    for e in v.element_indices(n) {
        for &input in f.feedthrough {
            let u = by_vr(vr_of(input)).expect("a feedthrough names a family");
            out.extend(u.element_indices(n).map(|ue| (e, u.vr, ue)));
        }
        // the FMI 2.0 variable of element e (1-based arrays here, per-node 0-based there)
        let index = if f.shape == Shape::Scalar {
            0
        } else {
            e - 1 + f.shape.first_index()
        };
        let scalar = table
            .by_vr(table.vr_of(f.var, index))
            .expect("an element of a family is in the table");
        for s in state_dependencies(&scalar, n) {
            let state = table.state_variable(s);
            let element = match state.family.shape {
                Shape::Scalar => 0,
                shape => state.index - shape.first_index() + 1,
            };
            out.push((e, vr_of(state.family.var), element));
        }
        if out.len() > MAX_DEPENDENCY_PAIRS {
            return Err(out.len());
        }
    }
    Ok(out)
}

/// The knowns output `v` depends on, whole variables (the XML's `<Output dependencies>`, which
/// does not change with `N`): the value references of [`output_dependencies`] at the default
/// `N`, ascending.
pub fn output_dependency_vrs(v: &Variable3) -> Vec<u32> {
    let mut vrs: Vec<u32> = output_dependencies(v, DEFAULT_LINKS)
        .expect("the default beam's dependencies are few")
        .into_iter()
        .map(|(_, vr, _)| vr)
        .collect();
    vrs.sort_unstable();
    vrs.dedup();
    vrs
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn value_references_are_unique_and_found_again() {
        assert!(FAMILIES.len() < N_JOINTS_VR as usize);
        let vars = all();
        assert_eq!(vars.len(), FAMILIES.len() + 4);
        let mut seen = std::collections::HashSet::new();
        for v in &vars {
            assert!(seen.insert(v.vr));
            assert_eq!(by_vr(v.vr), Some(*v));
        }
        assert_eq!(vr_of(Var::Time), 0);
        assert_eq!(vr_of(Var::N), 1);
        assert!(by_vr(FAMILIES.len() as u32).is_none());
    }

    #[test]
    fn per_element_dependencies_are_counted_and_bounded() {
        let y_exact = by_vr(vr_of(Var::YExact)).unwrap();
        // element k depends on the k + 1 node heights p[0..=k] and on no input:
        // sum over k = 1..=N of (k + 1) = N (N + 3) / 2 pairs
        let n = 100;
        let deps = output_dependencies(&y_exact, n).unwrap();
        assert_eq!(deps.len(), n * (n + 3) / 2);
        let p = vr_of(Var::P);
        assert!(deps.iter().all(|&(k, vr, e)| vr == p && e <= k + 1));
        // 5e7 pairs at N = 10^4: refused, not allocated
        assert!(output_dependencies(&y_exact, 10_000).is_err());
        // a_tip: the four inputs, every node height and velocity, y_m, v_m, y_H and the robot's
        // y_R (the clamp's springs pull toward it)
        let a_tip = by_vr(vr_of(Var::ATip)).unwrap();
        let n = 100_000;
        assert_eq!(
            output_dependencies(&a_tip, n).unwrap().len(),
            4 + 2 * (n + 1) + 4
        );
    }

    #[test]
    fn arrays_name_their_length() {
        let m0 = by_vr(vr_of(Var::M0)).unwrap();
        assert_eq!(m0.count(10), 9);
        assert_eq!(m0.dimension(), Some(N_JOINTS_VR));
        let theta = by_vr(vr_of(Var::Theta)).unwrap();
        assert_eq!(theta.dimension(), Some(1));
        assert_eq!(theta.element_indices(3), 1..=3);
        let p = by_vr(vr_of(Var::DerP)).unwrap();
        assert_eq!((p.count(6), p.dimension()), (7, Some(N_NODES_VR)));
        assert_eq!(p.element_indices(6), 1..=7);
        let n = by_vr(1).unwrap();
        assert_eq!(
            (n.ty(), n.causality()),
            (Type3::UInt64, "structuralParameter")
        );
    }
}
