use clap::Parser;
use std::process::ExitCode;
use tailless::cli::Cli;

fn main() -> ExitCode {
    let cli = Cli::parse();
    match tailless::run(&cli.command).and_then(|out| out.print(cli.json)) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", tailless::output::error_text(&e));
            ExitCode::FAILURE
        }
    }
}
