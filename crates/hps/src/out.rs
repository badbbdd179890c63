//! Standard output that tolerates a closed pipe (`hps … | head`): the
//! reader went away, so the program ends quietly instead of panicking.

use std::io::Write;

pub fn print(s: &str) {
    let mut o = std::io::stdout().lock();
    if o.write_all(s.as_bytes()).and_then(|_| o.flush()).is_err() {
        std::process::exit(0);
    }
}

/// `println!` through [`print`].
macro_rules! outln {
    () => { $crate::out::print("\n") };
    ($($t:tt)*) => { $crate::out::print(&format!("{}\n", format_args!($($t)*))) };
}
pub(crate) use outln;
