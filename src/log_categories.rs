//! The log categories of the FMU, as data: the one table that both model descriptions declare
//! (`LogCategories`) and the FMI logger files its messages under. A description names FMI
//! functions and statuses, so it is written once with the version's prefix (`fmi2`, `fmi3`) as
//! an argument ([`FmiVersion::prefix`]).

use std::ffi::CStr;

/// An FMI version this crate ships, for the names of its functions and statuses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FmiVersion {
    /// FMI 2.0 (`fmi2DoStep`, `fmi2Error`, ...).
    Fmi2,
    /// FMI 3.0 (`fmi3DoStep`, `fmi3Error`, ...).
    Fmi3,
}

impl FmiVersion {
    /// The prefix of every function and status name: `"fmi2"` or `"fmi3"`.
    pub fn prefix(self) -> &'static str {
        match self {
            FmiVersion::Fmi2 => "fmi2",
            FmiVersion::Fmi3 => "fmi3",
        }
    }
}

/// A log category, in the order the model descriptions declare them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Category {
    /// `logStatusError`: calls that return Error or Fatal.
    Error = 0,
    /// `logStatusWarning`: calls that return Warning or Discard.
    Warning = 1,
    /// `logCalls`: every call with its arguments.
    Calls = 2,
    /// `logAll`: all of the above.
    All = 3,
}

impl Category {
    /// Every category, in declaration order.
    pub const ALL: [Category; 4] = [
        Category::Error,
        Category::Warning,
        Category::Calls,
        Category::All,
    ];

    /// The category's name as declared in the model description.
    pub fn name(self) -> &'static str {
        match self {
            Category::Error => "logStatusError",
            Category::Warning => "logStatusWarning",
            Category::Calls => "logCalls",
            Category::All => "logAll",
        }
    }

    /// The name as a C string, for the importer's logger.
    pub fn c_name(self) -> &'static CStr {
        match self {
            Category::Error => c"logStatusError",
            Category::Warning => c"logStatusWarning",
            Category::Calls => c"logCalls",
            Category::All => c"logAll",
        }
    }

    /// The category's description in the model description of FMI version `v`.
    pub fn description(self, v: FmiVersion) -> String {
        let p = v.prefix();
        match self {
            Category::Error => format!("Calls that return {p}Error or {p}Fatal, with the reason"),
            Category::Warning => {
                format!("Calls that return {p}Warning or {p}Discard, with the reason")
            }
            Category::Calls => format!("Every {p} function call with its arguments"),
            Category::All => "All of the above".to_string(),
        }
    }

    /// The category named `name`, if any.
    pub fn from_name(name: &str) -> Option<Category> {
        Category::ALL.into_iter().find(|c| c.name() == name)
    }

    /// Every category's name, comma-separated (for messages).
    pub fn names() -> String {
        Category::ALL.map(Category::name).join(", ")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn c_names_match_the_names() {
        for c in Category::ALL {
            assert_eq!(c.c_name().to_str().unwrap(), c.name());
            assert_eq!(Category::from_name(c.name()), Some(c));
        }
    }

    #[test]
    fn descriptions_name_the_version_functions() {
        let d = Category::Error.description(FmiVersion::Fmi3);
        assert_eq!(
            d,
            "Calls that return fmi3Error or fmi3Fatal, with the reason"
        );
        assert!(!Category::Calls
            .description(FmiVersion::Fmi2)
            .contains("fmi3"));
    }
}
