//! The `riss` binary: without a subcommand it opens the editor window (on the file given,
//! or the embedded default scene); with one it runs the command line (see [`riss::cli`]).

use std::io::Write;
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = match riss::cli::parse(std::env::args_os()) {
        Ok(cli) => cli,
        // Help and version print to stdout and exit 0; usage errors print to stderr and
        // exit 2.
        Err(e) => e.exit(),
    };
    if cli.command.is_none() {
        return editor(cli.file);
    }
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    let mut err = std::io::stderr();
    let result = riss::cli::run(&cli, &mut out, &mut err).and_then(|()| Ok(out.flush()?));
    match result {
        Ok(()) => ExitCode::SUCCESS,
        // `riss pick ... | head`: the reader left; that is not an error worth a message.
        Err(riss::Error::Output(e)) if e.kind() == std::io::ErrorKind::BrokenPipe => {
            ExitCode::SUCCESS
        }
        Err(e) => {
            let e = anyhow::Error::new(e);
            eprintln!("riss: error: {e}");
            ExitCode::FAILURE
        }
    }
}

/// Opens the editor window; without a display says so and points at the command line.
fn editor(file: Option<std::path::PathBuf>) -> ExitCode {
    if cfg!(target_os = "linux")
        && std::env::var_os("DISPLAY").is_none_or(|d| d.is_empty())
        && std::env::var_os("WAYLAND_DISPLAY").is_none_or(|d| d.is_empty())
    {
        eprintln!(
            "riss: error: cannot open the editor window: no display (DISPLAY and \
             WAYLAND_DISPLAY are unset). The command line works without one: riss info, \
             riss pick, riss render, riss convert (riss --help)."
        );
        return ExitCode::FAILURE;
    }
    let startup = match file {
        Some(path) => riss::ui::Startup::File(path),
        None => riss::ui::Startup::DefaultScene,
    };
    match riss::ui::run(startup) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            let e = anyhow::Error::new(e).context("cannot open the editor window");
            eprintln!("riss: error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
