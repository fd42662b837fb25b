//! The one line `ggl` prints for an error.

use std::fmt::Write;

/// `err` and its causes joined by ": ", each cause once. The library errors name their cause
/// in their own message (`"scan.ply: No such file or directory"`) and also return it as their
/// `source()`, so that a program printing only the top error still sees it; a cause whose text
/// already ends the message is not repeated.
pub fn error_message(err: &anyhow::Error) -> String {
    let mut message = String::new();
    for (i, cause) in err.chain().enumerate() {
        let text = cause.to_string();
        if i == 0 {
            message = text;
        } else if !message.ends_with(&text) {
            let _ = write!(message, ": {text}");
        }
    }
    message
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An error shaped as the libraries' file errors: its message names its cause.
    #[derive(Debug)]
    struct NamedIo {
        path: String,
        source: std::io::Error,
    }

    impl std::fmt::Display for NamedIo {
        fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            write!(f, "{}: {}", self.path, self.source)
        }
    }

    impl std::error::Error for NamedIo {
        fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
            Some(&self.source)
        }
    }

    fn missing(path: &str) -> NamedIo {
        NamedIo {
            path: path.into(),
            source: std::io::Error::new(std::io::ErrorKind::NotFound, "no such file"),
        }
    }

    #[test]
    fn a_cause_the_message_already_names_is_printed_once() {
        let err = anyhow::Error::new(missing("scan.ply"));
        assert_eq!(format!("{err:#}"), "scan.ply: no such file: no such file");
        assert_eq!(error_message(&err), "scan.ply: no such file");
    }

    #[test]
    fn context_and_causes_it_does_not_name_are_kept() {
        let err = anyhow::Error::new(missing("scan.ply")).context("reading the input");
        assert_eq!(
            error_message(&err),
            "reading the input: scan.ply: no such file"
        );
        let plain = anyhow::anyhow!("outer").context("top");
        assert_eq!(error_message(&plain), "top: outer");
    }
}
