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

/// `println!` through [`print`].
macro_rules! outln {
    () => { $crate::out::print("\n") };
    ($($t:tt)*) => { $crate::out::print(&format!("{}\n", format_args!($($t)*))) };
}
pub(crate) use outln;
