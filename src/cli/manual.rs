//! `seda completions SHELL` (a shell's completion script on stdout, from
//! clap_complete) and `seda man [DIR]` (roff man pages from clap_mangen:
//! `seda.1` and one `seda-COMMAND.1` per subcommand, written in one output
//! transaction; an existing file there that is not a seda man page is
//! never overwritten).

use super::{Failure, usage};
use clap::{Args, CommandFactory};
use clap_complete::Shell;
use seda::output::OutputSet;
use std::path::{Path, PathBuf};

#[derive(Args)]
pub struct CompletionsArgs {
    /// The shell to complete for: bash, zsh, fish, elvish or powershell.
    #[arg(value_enum)]
    shell: Shell,
}

#[derive(Args)]
pub struct ManArgs {
    /// Folder for the pages (created if missing): seda.1 and seda-COMMAND.1 per subcommand.
    #[arg(default_value = "man")]
    dir: PathBuf,
}

/// Print the completion script of `a.shell` on stdout.
pub fn completions(a: &CompletionsArgs) -> Result<(), Failure> {
    let mut cmd = super::Cli::command();
    let mut buf = Vec::new();
    clap_complete::generate(a.shell, &mut cmd, "seda", &mut buf);
    use std::io::Write as _;
    let mut stdout = std::io::stdout().lock();
    if stdout.write_all(&buf).and_then(|_| stdout.flush()).is_err() {
        // stdout closed (`| head`): nothing more to say
        std::process::exit(0);
    }
    Ok(())
}

/// The man pages: (file name, roff text), `seda.1` first.
pub fn pages() -> Result<Vec<(String, Vec<u8>)>, Failure> {
    let mut cmd = super::Cli::command();
    cmd.build();
    let mut out = Vec::new();
    let render = |c: &clap::Command, name: &str| -> Result<(String, Vec<u8>), Failure> {
        let mut buf = Vec::new();
        clap_mangen::Man::new(c.clone())
            .title(name.to_string())
            .source(format!("seda {}", env!("CARGO_PKG_VERSION")))
            .manual("seda manual")
            .render(&mut buf)
            .map_err(|e| Failure::new(seda::error::ErrorKind::Failed, e))?;
        Ok((format!("{name}.1"), buf))
    };
    out.push(render(&cmd, "seda")?);
    for sub in cmd.get_subcommands().filter(|s| s.get_name() != "help") {
        out.push(render(sub, &format!("seda-{}", sub.get_name()))?);
    }
    Ok(out)
}

/// Is the file at `path` a man page seda wrote (its title line names a
/// seda page)? A missing file counts as one (nothing to lose).
fn ours(path: &Path) -> bool {
    match std::fs::read(path) {
        Ok(bytes) => String::from_utf8_lossy(&bytes)
            .lines()
            .take(20)
            .any(|l| l.starts_with(".TH seda")),
        Err(_) => true,
    }
}

/// Write every page into `a.dir`, all or none.
pub fn man(a: &ManArgs) -> Result<(), Failure> {
    let pages = pages()?;
    let mut outputs = OutputSet::new();
    let mut written = Vec::new();
    for (name, text) in &pages {
        let path = a.dir.join(name);
        if !ours(&path) {
            return Err(usage(format!(
                "{}: exists and is not a seda man page; will not overwrite it\n  help: name another folder: seda man DIR",
                path.display()
            )));
        }
        outputs.declare(&path)?;
        outputs.stage(&path, text)?;
        written.push(path);
    }
    outputs.commit()?;
    out!(
        "wrote {} man pages to {}: {}",
        written.len(),
        a.dir.display(),
        pages
            .iter()
            .map(|(n, _)| n.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    );
    Ok(())
}
