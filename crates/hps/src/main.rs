//! `hps`: the command-line front end. It parses flags, reads files, calls the
//! numerical crates and writes results; it is the only crate that touches
//! the file system or the terminal.

mod design;
mod frf_cmd;
mod io;
mod linearise_cmd;
mod optimise_cmd;
mod out;
mod progress;
mod report_beyond;
mod report_cmd;
mod simulate_cmd;
mod tables_cmd;

use std::io::Write;

use clap::{Parser, Subcommand};

/// Analysis and design of interconnected hydro-pneumatic truck suspensions.
#[derive(Parser)]
#[command(name = "hps", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Static equilibrium, linear state space (A, B, C, D) and modal table.
    Linearise(linearise_cmd::Args),
    /// Frequency responses G11…G33 of several designs: SVGs and CSV.
    Frf(frf_cmd::Args),
    /// Conductor sizing on clarabel: weighted optimum, Pareto front, semi-active schedule.
    Optimise(optimise_cmd::Args),
    /// The whole study as a folder with index.html, SVGs, CSVs and study.json.
    Report(report_cmd::Args),
    /// The paper's Table 2: peak tyre forces over the 5 km/h bump.
    Table2(tables_cmd::Table2Args),
    /// The paper's Table 3: tandem DLSC on random roads, spectral and time domain.
    Table3(tables_cmd::Table3Args),
    /// Nonlinear time-domain run over a speed bump or a random road.
    #[command(subcommand)]
    Simulate(simulate_cmd::Which),
}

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
                let _ = write!(std::io::stderr().lock(), "{text}");
            } else {
                // --help and --version go to stdout, which may be full.
                out::print(&text);
            }
            std::process::exit(e.exit_code());
        }
    };
    let result = match cli.command {
        Command::Linearise(a) => linearise_cmd::run(a),
        Command::Simulate(w) => simulate_cmd::run(w),
        Command::Frf(a) => frf_cmd::run(a),
        Command::Table2(a) => tables_cmd::run2(a),
        Command::Report(a) => report_cmd::run(a),
        Command::Optimise(a) => optimise_cmd::run(a),
        Command::Table3(a) => tables_cmd::run3(a),
    };
    if let Err(err) = result {
        // Never eprintln! here: stderr may be closed, and that must not panic.
        let mut text = format!("error: {err}\n");
        for cause in err.chain().skip(1) {
            text += &format!("  caused by: {cause}\n");
        }
        io::exit(1, Some(text.trim_end()));
    }
}
