//! `hps`: the command-line front end. It parses the arguments and calls the
//! `hps` library ([`hps::Cli::run`]); it owns the process: the standard file
//! descriptors, the signal and panic hooks that roll back uncommitted
//! outputs, and the exit code.

use std::io::Write;

use clap::Parser;
use hps::{io, out, Cli};

/// Makes sure file descriptors 0, 1 and 2 are open: if hps was started with
/// one of them closed (`2>&-`), the first file it opened would get that
/// number and the error messages would go into an output file.
#[cfg(unix)]
fn occupy_standard_fds() {
    use std::os::fd::AsRawFd;
    for _ in 0..3 {
        match std::fs::OpenOptions::new().write(true).open("/dev/null") {
            // A free standard descriptor was taken: keep it for the whole run.
            Ok(f) if f.as_raw_fd() <= 2 => std::mem::forget(f),
            _ => break,
        }
    }
}

fn main() {
    #[cfg(unix)]
    occupy_standard_fds();
    io::install_signal_cleanup();
    let default_hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        io::try_rollback_all();
        default_hook(info);
    }));
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let text = e.render().to_string();
            if e.use_stderr() {
                let _ = write!(std::io::stderr().lock(), "{}", out::printable(&text));
            } else {
                // --help and --version go to stdout, which may be full.
                out::print(&text);
            }
            std::process::exit(e.exit_code());
        }
    };
    let result = cli.run();
    if let Err(err) = result {
        // Never eprintln! here: stderr may be closed, and that must not panic.
        let mut text = format!("error: {err}\n");
        for cause in err.chain().skip(1) {
            text += &format!("  caused by: {cause}\n");
        }
        // A bad flag exits 2, like clap's usage errors; anything else 1.
        let usage = err.chain().any(|c| c.is::<hps::design::UsageError>());
        io::exit(if usage { 2 } else { 1 }, Some(text.trim_end()));
    }
}
