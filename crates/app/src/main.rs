//! The `riss` binary: parses the command line and runs it (see [`riss::cli`]). The
//! editor window does not exist yet; without a subcommand riss prints the default scene's
//! hierarchy and the list of subcommands.

use std::io::Write;
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = match riss::cli::parse(std::env::args_os()) {
        Ok(cli) => cli,
        // Help and version print to stdout and exit 0; usage errors print to stderr and
        // exit 2.
        Err(e) => e.exit(),
    };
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
