//! `hps`: the command-line front end. It parses flags, reads files, calls the
//! numerical crates and writes results; it is the only crate that touches
//! the file system or the terminal.

mod design;
mod frf_cmd;
mod io;
mod linearise_cmd;
mod optimise_cmd;
mod out;
mod report_beyond;
mod report_cmd;
mod simulate_cmd;
mod tables_cmd;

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

fn main() {
    let cli = Cli::parse();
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
        eprintln!("error: {err}");
        for cause in err.chain().skip(1) {
            eprintln!("  caused by: {cause}");
        }
        std::process::exit(1);
    }
}
