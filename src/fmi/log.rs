//! Messages to the importer's logger: categories, filtering, formatting.
//!
//! Every message is formatted in Rust, capped at [`MAX_MESSAGE_BYTES`], and handed to the
//! importer's C-variadic logger as its `message` with every `%` doubled and no trailing
//! arguments. A logger that runs `vsnprintf(message, args)` (FMPy's native proxy, fmusim) prints
//! the text unchanged; one that prints `message` raw (a ctypes logger, which cannot see variadic
//! arguments: FMPy #75) still shows the text, not a `%s` placeholder. The original
//! `componentEnvironment` and `instanceName` are passed back on every call.
//!
//! Which messages are sent: a message that explains a returned status (warning, discard, error,
//! fatal) always; a `logCalls` message only with debug logging on and `logCalls` (or `logAll`)
//! enabled, or no category list given.

use super::{Status, DISCARD, ERROR, FATAL, OK, WARNING};
pub use crate::log_categories::Category;
use std::ffi::{CStr, CString};
use std::os::raw::{c_char, c_int, c_void};

/// Longest message text (bytes, before `%` is doubled) sent to the logger; longer ones are cut
/// at a character boundary. Doubled, it stays under the 2048-byte buffer of FMPy's proxy.
pub const MAX_MESSAGE_BYTES: usize = 1000;

/// The category reporting a returned `status` (`logCalls` for OK).
pub fn category_of_status(status: Status) -> Category {
    match status {
        WARNING | DISCARD => Category::Warning,
        ERROR | FATAL => Category::Error,
        _ => Category::Calls,
    }
}

/// Where messages go: FMI 2.0's C-variadic logger (copied from the callback struct), or FMI
/// 3.0's `fmi3LogMessageCallback`, which takes the text as it is and no instance name.
#[derive(Clone, Copy, Debug)]
pub enum Sink {
    /// FMI 2.0: the `logger` and `componentEnvironment` of the `fmi2CallbackFunctions` given to
    /// `fmi2Instantiate`, copied by value.
    Fmi2 {
        /// The importer's pointer, passed back unchanged.
        environment: *mut c_void,
        /// `fmi2CallbackLogger`; `None` (NULL): log nowhere.
        logger: Fmi2Logger,
    },
    /// FMI 3.0: the `instanceEnvironment` and the `logMessage` callback of
    /// `fmi3InstantiateCoSimulation`.
    Fmi3 {
        /// The importer's pointer, passed back unchanged.
        environment: *mut c_void,
        /// `fmi3LogMessageCallback`; `None` (NULL): log nowhere.
        log_message: Fmi3LogMessage,
    },
}

/// FMI 2.0's `fmi2CallbackLogger` (`fmi2FunctionTypes.h`): environment, instance name, status,
/// category, then a printf format and its arguments.
pub type Fmi2Logger = Option<
    unsafe extern "C" fn(
        component_environment: *mut c_void,
        instance_name: *const c_char,
        status: c_int,
        category: *const c_char,
        message: *const c_char,
        ...
    ),
>;

/// FMI 3.0's `fmi3LogMessageCallback` (`fmi3FunctionTypes.h`): environment, status, category,
/// message; not variadic, so the message is not a format.
pub type Fmi3LogMessage = Option<
    unsafe extern "C" fn(
        instance_environment: *mut c_void,
        status: c_int,
        category: *const c_char,
        message: *const c_char,
    ),
>;

/// The instance's copy of the importer's logger, its instance name and the debug-logging
/// settings.
#[derive(Clone, Debug)]
pub struct Logger {
    sink: Option<Sink>,
    instance_name: CString,
    debug: bool,
    /// Bit `c` set: category `c` enabled (meaningful only with `debug`).
    enabled: u32,
}

impl Logger {
    /// A logger sending to `sink` (`None`: nowhere), for the instance `instance_name`, with
    /// debug logging `debug` and every category enabled.
    pub fn with_sink(sink: Option<Sink>, instance_name: &str, debug: bool) -> Self {
        Logger {
            sink,
            instance_name: c_string(instance_name),
            debug,
            enabled: all_categories(),
        }
    }

    /// The instance name.
    pub fn instance_name(&self) -> &CStr {
        &self.instance_name
    }

    /// Whether debug logging is on.
    pub fn debug(&self) -> bool {
        self.debug
    }

    /// `fmi2SetDebugLogging`, `fmi3SetDebugLogging`: switches debug logging and enables
    /// `categories` (all when empty). Returns the names that are not categories of this FMU
    /// (they are ignored).
    pub fn set_debug_logging(&mut self, on: bool, categories: &[String]) -> Vec<String> {
        self.debug = on;
        if categories.is_empty() {
            self.enabled = all_categories();
            return Vec::new();
        }
        let mut unknown = Vec::new();
        self.enabled = 0;
        for name in categories {
            match Category::from_name(name) {
                Some(Category::All) => self.enabled = all_categories(),
                Some(c) => self.enabled |= 1 << c as u32,
                None => unknown.push(name.clone()),
            }
        }
        unknown
    }

    /// Whether a message of category `c` would be sent (see the module doc).
    pub fn wants(&self, c: Category) -> bool {
        match c {
            Category::Calls | Category::All => self.debug && self.enabled & (1 << c as u32) != 0,
            _ => true,
        }
    }

    /// Sends `message` with `status` in the category of that status ([`category_of_status`]).
    pub fn status(&self, status: Status, message: &str) {
        self.log(status, category_of_status(status), message);
    }

    /// Sends a `logCalls` message, built only when it would be sent.
    pub fn call(&self, message: impl FnOnce() -> String) {
        if self.wants(Category::Calls) {
            self.log(OK, Category::Calls, &message());
        }
    }

    /// Sends `message` if category `c` is wanted and a logger was given.
    pub fn log(&self, status: Status, c: Category, message: &str) {
        if !self.wants(c) {
            return;
        }
        match self.sink {
            None => {}
            Some(Sink::Fmi2 {
                environment,
                logger,
            }) => {
                let Some(logger) = logger else { return };
                let text = printf_safe(message);
                // SAFETY: the importer promised a valid logger for the instance's lifetime;
                // every pointer passed is a NUL-terminated string that outlives the call, and
                // the format has no conversion left (every `%` is doubled), so no variadic
                // argument is read.
                unsafe {
                    logger(
                        environment,
                        self.instance_name.as_ptr(),
                        status,
                        c.c_name().as_ptr(),
                        text.as_ptr(),
                    );
                }
            }
            Some(Sink::Fmi3 {
                environment,
                log_message,
            }) => {
                let Some(logger) = log_message else { return };
                // the FMI 3.0 logger is not a printf: the text goes as it is (capped, NULs
                // replaced), with the instance name in front since the callback has no argument
                // for it
                let text = capped(&format!(
                    "[{}] {message}",
                    self.instance_name.to_string_lossy()
                ));
                // SAFETY: as above; the callback takes exactly these four arguments.
                unsafe {
                    logger(environment, status, c.c_name().as_ptr(), text.as_ptr());
                }
            }
        }
    }
}

fn all_categories() -> u32 {
    (1 << Category::ALL.len()) - 1
}

/// `s` as a C string, interior NULs replaced by `?`.
fn c_string(s: &str) -> CString {
    CString::new(s.replace('\0', "?")).unwrap_or_default()
}

/// `message` cut to [`MAX_MESSAGE_BYTES`] at a character boundary, NULs replaced, every `%`
/// doubled: a printf format that prints exactly the (cut) text.
pub fn printf_safe(message: &str) -> CString {
    c_string(&cut(message).replace('%', "%%"))
}

/// `message` cut to [`MAX_MESSAGE_BYTES`] at a character boundary, NULs replaced.
pub fn capped(message: &str) -> CString {
    c_string(&cut(message))
}

fn cut(message: &str) -> String {
    let mut cut = message.len().min(MAX_MESSAGE_BYTES);
    while !message.is_char_boundary(cut) {
        cut -= 1;
    }
    let mut text = message[..cut].replace('\0', "?");
    if cut < message.len() {
        text.push_str(" [...]");
    }
    text
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_are_capped_and_percent_safe() {
        let s = printf_safe("100% of 5%s\0x");
        assert_eq!(s.to_str().unwrap(), "100%% of 5%%s?x");
        let long = "é".repeat(MAX_MESSAGE_BYTES); // 2 bytes each: the cut falls mid-character
        let s = printf_safe(&long);
        let t = s.to_str().unwrap();
        assert!(
            t.len() <= MAX_MESSAGE_BYTES + 6 && t.ends_with(" [...]"),
            "{}",
            t.len()
        );
    }

    #[test]
    fn call_logging_follows_the_debug_switch_and_categories() {
        let mut l = Logger::with_sink(None, "x", false);
        assert!(!l.wants(Category::Calls) && l.wants(Category::Error));
        assert!(l.set_debug_logging(true, &[]).is_empty());
        assert!(l.wants(Category::Calls));
        let unknown = l.set_debug_logging(true, &["logStatusError".into(), "bogus".into()]);
        assert_eq!(unknown, vec!["bogus".to_string()]);
        assert!(!l.wants(Category::Calls) && l.wants(Category::Error));
        l.set_debug_logging(true, &["logAll".into()]);
        assert!(l.wants(Category::Calls));
    }
}
