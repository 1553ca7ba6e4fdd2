//! Messages to the host's logger: always with the FMU's own copy of the instance name, the
//! host's `componentEnvironment` and a declared category, and safe as a printf format.

use std::ffi::CString;

use crate::c_types::{
    fmi2CallbackLogger, fmi2ComponentEnvironment, fmi2String, fmi3LogMessageCallback, Status,
};

/// `<LogCategories>`: name and description, in the order of the XML.
pub const CATEGORIES: [(&str, &str); 7] = [
    ("logEvents", "Initialization, steps, resets and termination"),
    ("logStatusWarning", "Calls that returned fmi2Warning"),
    ("logStatusDiscard", "Calls that returned fmi2Discard"),
    ("logStatusError", "Calls that returned fmi2Error"),
    ("logStatusFatal", "Calls that returned fmi2Fatal"),
    (
        "logFmiCall",
        "Every call of an FMI function, with its arguments",
    ),
    ("logAll", "Everything above"),
];

/// One of [`CATEGORIES`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Category {
    Events = 0,
    StatusWarning = 1,
    StatusDiscard = 2,
    StatusError = 3,
    StatusFatal = 4,
    FmiCall = 5,
}

impl Category {
    pub fn for_status(status: Status) -> Category {
        match status {
            Status::Warning => Category::StatusWarning,
            Status::Discard => Category::StatusDiscard,
            Status::Error => Category::StatusError,
            Status::Fatal => Category::StatusFatal,
            Status::Ok | Status::Pending => Category::Events,
        }
    }
    fn name(self) -> &'static str {
        CATEGORIES[self as usize].0
    }
}

const LOG_ALL: usize = 6;

/// Every bit of [`Logger`]'s `enabled`.
const ALL_CATEGORIES: u8 = (1 << CATEGORIES.len()) - 1;

/// The host's logger and what it wants to hear.
/// The host's logging function: FMI 2.0's (instance name, printf format) or FMI 3.0's
/// (`logMessage`: plain text, no instance name).
#[derive(Clone, Copy)]
enum Callback {
    Fmi2(fmi2CallbackLogger),
    Fmi3(fmi3LogMessageCallback),
}

pub struct Logger {
    callback: Callback,
    environment: fmi2ComponentEnvironment,
    instance_name: CString,
    /// One bit per entry of [`CATEGORIES`] (bit `i` for entry `i`): a call's test of its
    /// category and `logAll` is one instruction.
    enabled: u8,
}

/// Doubles `%` (hosts format the message with printf) and `#` (FMI's `#r12#` value-reference
/// escapes), and drops interior NULs.
pub fn escape(message: &str) -> CString {
    let mut out = Vec::with_capacity(message.len() + 8);
    for b in message.bytes() {
        match b {
            0 => {}
            b'%' => out.extend_from_slice(b"%%"),
            b'#' => out.extend_from_slice(b"##"),
            _ => out.push(b),
        }
    }
    CString::new(out).unwrap_or_default()
}

impl Logger {
    pub fn new(
        callback: fmi2CallbackLogger,
        environment: fmi2ComponentEnvironment,
        instance_name: CString,
        logging_on: bool,
    ) -> Logger {
        let mut logger = Logger {
            callback: Callback::Fmi2(callback),
            environment,
            instance_name,
            enabled: 0,
        };
        logger.set_all(logging_on);
        logger
    }

    /// The logger of an FMI 3.0 instance: `logMessage` and the host's `instanceEnvironment`.
    pub fn fmi3(
        callback: fmi3LogMessageCallback,
        environment: fmi2ComponentEnvironment,
        instance_name: CString,
        logging_on: bool,
    ) -> Logger {
        let mut logger = Logger {
            callback: Callback::Fmi3(callback),
            environment,
            instance_name,
            enabled: 0,
        };
        logger.set_all(logging_on);
        logger
    }

    pub fn instance_name(&self) -> &str {
        self.instance_name.to_str().unwrap_or("?")
    }

    pub fn set_all(&mut self, on: bool) {
        self.enabled = if on { ALL_CATEGORIES } else { 0 };
    }

    /// Turns one category on or off; `false` when no such category is declared.
    pub fn set(&mut self, name: &str, on: bool) -> bool {
        match CATEGORIES.iter().position(|(n, _)| *n == name) {
            Some(LOG_ALL) => {
                self.set_all(on);
                true
            }
            Some(i) => {
                if on {
                    self.enabled |= 1 << i;
                } else {
                    self.enabled &= !(1 << i);
                }
                true
            }
            None => false,
        }
    }

    #[inline(always)]
    pub fn is_enabled(&self, category: Category) -> bool {
        self.enabled & (1 << category as usize | 1 << LOG_ALL) != 0
    }

    /// Sends a message when its category is on. Errors, fatal errors and discards (a step
    /// that could not be completed) are always sent: a failure never goes unexplained.
    pub fn log(&self, status: Status, category: Category, message: &str) {
        let always = matches!(status, Status::Error | Status::Fatal | Status::Discard);
        if !always && !self.is_enabled(category) {
            return;
        }
        self.send(status, category, message);
    }

    fn send(&self, status: Status, category: Category, message: &str) {
        let callback = match self.callback {
            Callback::Fmi2(callback) => callback,
            Callback::Fmi3(None) => return,
            Callback::Fmi3(Some(callback)) => {
                // FMI 3.0: plain text (no printf escapes), interior NULs dropped, in FMI
                // 3.0's words (the instance's messages are shared with FMI 2.0).
                let message = crate::fmi3_words::fmi3_words(message);
                let text = CString::new(message.replace('\0', "")).unwrap_or_default();
                let category = CString::new(category.name()).unwrap_or_default();
                // SAFETY: the host's logMessage; both strings live until it returns.
                unsafe {
                    callback(
                        self.environment,
                        status as i32,
                        category.as_ptr(),
                        text.as_ptr(),
                    )
                };
                return;
            }
        };
        // SAFETY: the instance name is a NUL-terminated string this logger owns.
        unsafe {
            send(
                callback,
                self.environment,
                self.instance_name.as_ptr(),
                status,
                category,
                message,
            )
        }
    }

    /// The host's callback, its `componentEnvironment` and the instance name (valid as long
    /// as this logger lives), for the header of a marked pointer.
    /// An FMI 3.0 logger has no such parts: `None` (a foreign-instance refusal is then not
    /// logged through it).
    pub fn raw_parts(&self) -> Option<(fmi2CallbackLogger, fmi2ComponentEnvironment, fmi2String)> {
        match self.callback {
            Callback::Fmi2(callback) => {
                Some((callback, self.environment, self.instance_name.as_ptr()))
            }
            Callback::Fmi3(_) => None,
        }
    }
}

/// Sends one message to a host's logger, escaped, under a declared category.
///
/// # Safety
/// `instance_name` is NULL or a NUL-terminated string that lives during the call; the
/// callback is the host's logger with the signature of `fmi2CallbackLogger`.
pub unsafe fn send(
    callback: fmi2CallbackLogger,
    environment: fmi2ComponentEnvironment,
    instance_name: fmi2String,
    status: Status,
    category: Category,
    message: &str,
) {
    let Some(callback) = callback else {
        return;
    };
    let text = escape(message);
    let category = CString::new(category.name()).unwrap_or_default();
    // SAFETY: the host promised a logger with this signature; every pointer we pass is a
    // valid NUL-terminated string that lives until the call returns.
    callback(
        environment,
        instance_name,
        status as i32,
        category.as_ptr(),
        text.as_ptr(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escaping_makes_messages_safe_as_printf_formats() {
        assert_eq!(
            escape("100% of #r12#").to_str().unwrap(),
            "100%% of ##r12##"
        );
        assert_eq!(escape("a\0b").to_str().unwrap(), "ab");
    }

    #[test]
    fn log_all_turns_every_category_on() {
        let mut l = Logger::new(
            None,
            std::ptr::null_mut(),
            CString::new("x").unwrap(),
            false,
        );
        assert!(!l.is_enabled(Category::FmiCall));
        assert!(l.set("logAll", true));
        assert!(l.is_enabled(Category::FmiCall) && l.is_enabled(Category::Events));
        assert!(!l.set("logNothing", true));
    }
}
