//! `friq lsp`: a Language Server Protocol 3.17 server for `.frb` files on stdin and stdout.
//!
//! Built on `lsp-server` (the message types and channels rust-analyzer uses) and `lsp-types`,
//! with a synchronous main loop ([`server`]) and a stdio transport of its own that survives
//! malformed input ([`transport`]). Every fact about rule files comes through one adapter,
//! [`library`]: `friq check`'s diagnostics, the spans of a file's items, `friq fmt`'s
//! output, a rule's sentence and the settings' documentation.
//!
//! Documents are kept in memory with incremental sync ([`document`], UTF-16 positions). The
//! requests ([`requests`]): diagnostics with quick fixes ([`diagnostics`]), hover
//! ([`hover`]), completion ([`completion`]), formatting, definition, references and rename
//! ([`navigation`]), and document symbols ([`outline`]).

mod capabilities;
mod completion;
mod diagnostics;
mod document;
mod hover;
mod library;
mod navigation;
mod outline;
mod requests;
mod server;
mod transport;

/// Serve the Language Server Protocol on stdin and stdout, for editors.
///
/// Diagnostics are `friq check`'s, formatting is `friq fmt`'s; hovers explain terms, rules
/// and settings; completion offers terms, dimensions, quality words and settings where they
/// belong; definition, references and rename follow terms, dimensions and quality words.
/// The README shows how to use it from VS Code, Neovim and Helix. Exit code 0 after the
/// client's `shutdown` and `exit`, 1 when the input ends or `exit` comes without `shutdown`.
#[derive(clap::Args)]
pub struct Args {
    /// Accepted and ignored: stdio is the only transport (VS Code's client passes it).
    #[arg(long)]
    stdio: bool,
}

pub fn run(args: Args) -> super::Outcome {
    let _ = args.stdio;
    let (connection, io) = transport::stdio();
    let code = server::serve(&connection);
    drop(connection);
    if let Err(e) = io.join() {
        log(&format!("cannot write to the client: {e}"));
        return Ok(super::FAILURE);
    }
    Ok(code)
}

/// A line on stderr, which clients show as the server's log.
fn log(line: &str) {
    use std::io::Write;
    let _ = writeln!(std::io::stderr(), "friq lsp: {line}");
}
