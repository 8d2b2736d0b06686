//! The `rarefoam` command line: a thin clap front end, no physics and no parsing here.

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser, Debug)]
#[command(
    name = "rarefoam",
    version,
    about = "Rarefied multiphase flow (DSMC gas, regolith parcels, MPPIC) in OpenFOAM case directories",
    long_about = "Rarefied multiphase flow in OpenFOAM case directories.\n\
                  OpenFOAM-style single-dash options work too: `-case DIR` is `--case DIR`."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(clap::Args, Debug, Clone)]
struct CaseArg {
    /// The case directory (default: the current directory).
    #[arg(long = "case", value_name = "DIR", default_value = ".")]
    case: PathBuf,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Mesh the case from system/blockMeshDict (identical to Debian's OpenFOAM blockMesh).
    #[command(name = "blockMesh")]
    BlockMesh {
        #[command(flatten)]
        case: CaseArg,
        /// Use this blockMeshDict instead of system/blockMeshDict.
        #[arg(long)]
        dict: Option<PathBuf>,
    },
    /// Mesh statistics and quality, as OpenFOAM's checkMesh reports them.
    #[command(name = "checkMesh")]
    CheckMesh {
        #[command(flatten)]
        case: CaseArg,
    },
    /// Print a dictionary (expanded) or one entry of it, like OpenFOAM's foamDictionary.
    #[command(name = "foamDictionary")]
    FoamDictionary {
        /// The dictionary file.
        file: PathBuf,
        /// Print only this entry (scoped: `a/b/c` or `a.b.c`).
        #[arg(long)]
        entry: Option<String>,
        /// Print only the value of the entry, without its keyword.
        #[arg(long)]
        value: bool,
        /// Print the keywords of the dictionary (or of the entry's sub-dictionary).
        #[arg(long)]
        keywords: bool,
        /// Accepted for compatibility: the output is always expanded.
        #[arg(long)]
        expand: bool,
    },
    /// Check a case before a run: engines switched on, dictionaries, mesh and physics quality.
    Check {
        #[command(flatten)]
        case: CaseArg,
    },
    /// Run the solver as system/controlDict says.
    Run {
        #[command(flatten)]
        case: CaseArg,
        /// Number of threads (default: all cores; RAYON_NUM_THREADS is honoured).
        #[arg(long)]
        threads: Option<usize>,
    },
    /// Convert the case's time directories to VTK (Debian's foamToVTK works too).
    #[command(name = "toVTK")]
    ToVtk {
        #[command(flatten)]
        case: CaseArg,
    },
    /// Run the verification suite: error against run time for each case.
    Verify {
        /// Names of the verification cases (default: all).
        names: Vec<String>,
        /// The short ladder (CI).
        #[arg(long)]
        quick: bool,
        /// List the cases and exit.
        #[arg(long)]
        list: bool,
    },
    /// Print the keyword reference of every case file (docs/keywords.md).
    Keywords,
    /// Fill the start time with gas from system/dsmcInitialiseDict (as dsmcFoam's dsmcInitialise).
    #[command(name = "dsmcInitialise")]
    DsmcInitialise {
        #[command(flatten)]
        case: CaseArg,
        /// Re-seed the start time from its fields (rhoNMean, UMean, translationalT, internalT)
        /// with the current nEquivalentParticles of constant/dsmcProperties.
        #[arg(long = "fromFields")]
        from_fields: bool,
    },
}

/// OpenFOAM users write `-case DIR`, `-entry KEY`, `-value`: turn a single-dash word option into the
/// double-dash form clap knows. Single letters (`-h`, `-V`) and negative numbers are left alone.
fn openfoam_style_args(args: impl Iterator<Item = String>) -> Vec<String> {
    args.enumerate()
        .map(|(i, a)| {
            let is_word_opt = i > 0
                && a.len() > 2
                && a.starts_with('-')
                && !a.starts_with("--")
                && a[1..]
                    .chars()
                    .next()
                    .is_some_and(|c| c.is_ascii_alphabetic());
            if is_word_opt {
                format!("-{a}")
            } else {
                a
            }
        })
        .collect()
}

/// Print a run's text, or its error, and exit accordingly.
fn run_report(r: rarefoam::scene::RunResult<String>) -> ExitCode {
    match r {
        Ok(text) => {
            print!("{text}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("rarefoam: error: {e}");
            ExitCode::FAILURE
        }
    }
}

/// `rarefoam verify [NAME...]`: run the registered cases, one JSON report per line.
fn verify(names: &[String], quick: bool, list: bool) -> ExitCode {
    let ok = rarefoam::verification::command(
        names,
        quick,
        list,
        &mut std::io::stdout(),
        &mut std::io::stderr(),
    );
    if ok {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}

/// Print an error and exit non-zero; never a panic on user input.
fn report<T>(r: Result<T, rarefoam::foam::FoamError>) -> ExitCode {
    match r {
        Ok(_) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("rarefoam: error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn print_report(r: Result<String, rarefoam::foam::FoamError>) -> ExitCode {
    report(r.map(|text| print!("{text}")))
}

fn main() -> ExitCode {
    let cli = Cli::parse_from(openfoam_style_args(std::env::args()));
    match cli.command {
        Command::BlockMesh { case, dict } => report(rarefoam::apps::block_mesh::command(
            &case.case,
            dict.as_deref(),
        )),
        Command::CheckMesh { case } => {
            print_report(rarefoam::apps::check_mesh::command(&case.case))
        }
        Command::FoamDictionary {
            file,
            entry,
            value,
            keywords,
            expand: _,
        } => {
            let opts = rarefoam::apps::foam_dictionary::Options {
                entry,
                value,
                keywords,
            };
            print_report(rarefoam::apps::foam_dictionary::command(&file, &opts))
        }
        Command::Check { case } => run_report(rarefoam::run::check_case(&case.case)),
        Command::Keywords => {
            print!("{}", rarefoam::config::keywords_markdown());
            ExitCode::SUCCESS
        }
        Command::Run { case, threads } => {
            let opts = rarefoam::run::RunOptions {
                threads,
                quiet: false,
            };
            let mut out = std::io::stdout();
            run_report(rarefoam::run::run_case(&case.case, &opts, &mut out).map(|_| String::new()))
        }
        Command::DsmcInitialise { case, from_fields } => run_report(if from_fields {
            rarefoam::apps::dsmc_initialise::command_from_fields(&case.case)
        } else {
            rarefoam::apps::dsmc_initialise::command(&case.case)
        }),
        Command::ToVtk { case } => print_report(rarefoam::apps::to_vtk::command(&case.case)),
        Command::Verify { names, quick, list } => verify(&names, quick, list),
    }
}

#[cfg(test)]
mod tests {
    use super::openfoam_style_args;

    #[test]
    fn single_dash_word_options_become_double_dash() {
        let a = [
            "rarefoam",
            "blockMesh",
            "-case",
            "x",
            "-h",
            "--case",
            "-1.5",
        ]
        .map(String::from);
        let b = openfoam_style_args(a.into_iter());
        assert_eq!(
            b,
            [
                "rarefoam",
                "blockMesh",
                "--case",
                "x",
                "-h",
                "--case",
                "-1.5"
            ]
        );
    }
}
