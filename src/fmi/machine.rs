//! The shape of an FMI state machine, whatever the version: states numbered from 0 (each one a
//! bit of a mask), and for every function the mask of the states in which it may be called (like
//! Reference-FMUs' `MASK_fmi2*`, `src/fmi2Functions.c`; FMI-NOTES §6). Each version's face
//! names its states with `states!` ([`crate::fmi2::machine::FmiState`],
//! [`crate::fmi3::machine::State`]) and tabulates its functions with `funcs!`
//! (its `Func` is a [`Function`] of its states).

use std::marker::PhantomData;

/// The states of one FMI version's machine, as the core needs them: their bit in a mask, their
/// names, the Error and Fatal states every version has, how an FMU-state record carries them
/// ([`super::state`]), and the tag and free function of that version's instances
/// ([`super::entry::FmuInstance`]).
pub trait MachineState: Copy + PartialEq + std::fmt::Debug {
    /// Tag stored first in every live instance of this version, checked before an instance
    /// pointer is used, so that a foreign or freed-and-reused pointer is refused rather than
    /// misread where it can be.
    const INSTANCE_MAGIC: u64;
    /// The function that frees an instance, named in the message of a fatal error.
    const FREE: &'static str;
    /// The sticky state after a call returned Error (getters, FMU state, reset, free only).
    const ERROR: Self;
    /// The state after a call returned Fatal (free only).
    const FATAL: Self;
    /// Tag of a live [`super::state::Snapshot`] of this machine, checked before an `FMUstate`
    /// pointer is used.
    const SNAPSHOT_MAGIC: u64;
    /// How a size mismatch names the instance's `N` ("this FMU has", "this instance is
    /// configured with").
    const N_CONTEXT: &'static str;
    /// How restoring an FMU state of another `N` names the instance's ("this instance has N =",
    /// ...), and what follows the number.
    const RESTORE_N: (&'static str, &'static str);
    /// Its code: its number, its bit in a mask, its byte in the serialized state.
    fn code(self) -> u8;
    /// The state with code `c`, if a record may carry it (never Fatal).
    fn restorable(c: u8) -> Option<Self>;
    /// Whether the beam is initialised in this state (`None`: either, as in Error).
    fn initialized(self) -> Option<bool>;
    /// Its name, as in the FMI specification.
    fn name(self) -> &'static str;
    /// Its bit in a [`Function`] mask.
    fn bit(self) -> u16 {
        1 << self.code()
    }
    /// Whether only a Model Exchange instance (`Some(true)`) or only a Co-Simulation one
    /// (`Some(false)`) is ever in this state; `None` for the states both pass through.
    fn model_exchange(self) -> Option<bool> {
        None
    }
}

/// An exported function: its C name and the states of machine `S` in which it may be called.
#[derive(Debug, PartialEq, Eq)]
pub struct Function<S> {
    /// C name, e.g. `fmi2DoStep`.
    pub name: &'static str,
    /// Allowed states, one [`MachineState::bit`] each.
    pub allowed: u16,
    machine: PhantomData<fn() -> S>,
}

impl<S> Clone for Function<S> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<S> Copy for Function<S> {}

impl<S> Function<S> {
    /// The function `name` allowed in the states of mask `allowed`.
    pub const fn new(name: &'static str, allowed: u16) -> Self {
        Function {
            name,
            allowed,
            machine: PhantomData,
        }
    }

    /// The same states under the C name `name` (one mask for a family of functions).
    pub const fn named(self, name: &'static str) -> Self {
        Function::new(name, self.allowed)
    }
}

impl<S: MachineState> Function<S> {
    /// Whether the function may be called in `s`.
    pub fn allows(&self, s: S) -> bool {
        self.allowed & s.bit() != 0
    }

    /// `Err` with the reason when the function may not be called in `s`.
    pub fn check(&self, s: S) -> Result<(), String> {
        if self.allows(s) {
            Ok(())
        } else {
            Err(format!("illegal call in state {}", s.name()))
        }
    }
}

/// A machine's states: the enum (codes from 0, in order), and `ALL`, `from_code`, the const
/// `bit` of a mask and `spec_name`, its name as in the FMI specification (the variant's).
macro_rules! states {
    (
        $(#[$meta:meta])*
        pub enum $name:ident { $($(#[$vmeta:meta])* $v:ident = $code:literal,)* }
    ) => {
        $(#[$meta])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        pub enum $name {
            $($(#[$vmeta])* $v = $code,)*
        }

        impl $name {
            /// Every state, in code order.
            pub const ALL: [$name; [$($code),*].len()] = [$($name::$v),*];

            /// The state with code `c`.
            pub fn from_code(c: u8) -> Option<$name> {
                $name::ALL.get(usize::from(c)).copied()
            }

            /// The state's bit in a function's mask.
            pub const fn bit(self) -> u16 {
                1 << self as u16
            }

            /// Its name, as in the FMI specification.
            pub const fn spec_name(self) -> &'static str {
                match self {
                    $($name::$v => stringify!($v),)*
                }
            }
        }
    };
}
pub(crate) use states;

/// The table of a machine's functions: a `Func` constant each (of the `Func` type in scope
/// where it is invoked, FMI 2.0's or FMI 3.0's), and `ALL_FUNCS`.
macro_rules! funcs {
    ($($id:ident = $name:literal : $mask:expr;)*) => {
        $(
            #[doc = concat!("`", $name, "`.")]
            pub const $id: Func = Func::new($name, $mask);
        )*
        /// Every function that takes an instance, for tests and documentation.
        pub const ALL_FUNCS: &[Func] = &[$($id),*];
    };
}
pub(crate) use funcs;
