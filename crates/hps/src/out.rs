//! Standard output and standard error.
//!
//! stdout: a reader that went away (`hps … | head`, EPIPE) ends the program
//! quietly with exit 0; any other write error (a full disk, `> /dev/full`)
//! is reported on stderr and exits 1. Either way uncommitted outputs are
//! rolled back first ([`crate::io::exit`]).
//!
//! stderr: written with `writeln!` on the locked handle and its errors
//! ignored, so a closed or broken stderr never panics.

use std::io::Write;

pub fn print(s: &str) {
    let s = printable(s);
    let mut o = std::io::stdout().lock();
    if let Err(e) = o.write_all(s.as_bytes()).and_then(|_| o.flush()) {
        drop(o);
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            crate::io::exit(0, None);
        }
        crate::io::exit(
            1,
            Some(&format!("error: cannot write to standard output: {e}")),
        );
    }
}

/// Whether `c` must not reach a terminal as it is: a control character
/// other than newline and tab (an escape sequence would drive the terminal,
/// a carriage return overwrite the line), or an invisible format or bidi
/// character ([`hps_model::vehicle::hides_text`]).
fn unprintable(c: char) -> bool {
    (c.is_control() && c != '\n' && c != '\t') || hps_model::vehicle::hides_text(c)
}

/// `text` with every character that must not reach a terminal as it is
/// written as its escape (`\u{1b}`). Text from the user (a file's name, a
/// field of a vehicle or target file, serde's echo of an unknown key) can
/// reach stdout and stderr; this is the one place it is made safe. Text
/// without such characters is returned as it is.
pub fn printable(text: &str) -> std::borrow::Cow<'_, str> {
    if !text.chars().any(unprintable) {
        return std::borrow::Cow::Borrowed(text);
    }
    let mut out = String::with_capacity(text.len() + 16);
    for c in text.chars() {
        if unprintable(c) {
            out.extend(c.escape_unicode());
        } else {
            out.push(c);
        }
    }
    std::borrow::Cow::Owned(out)
}

/// `println!` through [`print`].
macro_rules! outln {
    () => { $crate::out::print("\n") };
    ($($t:tt)*) => { $crate::out::print(&format!("{}\n", format_args!($($t)*))) };
}
pub(crate) use outln;

#[cfg(test)]
mod tests {
    use super::printable;

    /// Escapes, carriage returns and bidi overrides are shown escaped;
    /// newlines, tabs and ordinary Unicode pass (found by a hostile-input
    /// sweep: an escape sequence in a vehicle field reached the terminal).
    #[test]
    fn only_characters_that_drive_a_terminal_are_escaped() {
        assert_eq!(printable("a\u{1b}[2Jb\rc"), "a\\u{1b}[2Jb\\u{d}c");
        assert_eq!(printable("x\u{202e}y"), "x\\u{202e}y");
        let plain = "Üç dingilli kamyon\n\tF_t_M_n = 1.5e5 N";
        assert!(matches!(printable(plain), std::borrow::Cow::Borrowed(p) if p == plain));
    }
}
