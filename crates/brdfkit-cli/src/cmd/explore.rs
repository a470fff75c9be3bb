//! `brdfkit explore [MATERIAL...] [--data DIR] [--port P] [--host ADDR]`: the interactive
//! explorer, served by this binary (crate brdfkit-explore); the first line on stdout is
//! `listening: http://HOST:PORT/`. Ctrl-C stops it.

use anyhow::{Result, anyhow};
use std::io::Write;
use std::net::{IpAddr, SocketAddr};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// Materials to open: .json/.toml files, inline JSON, measured files (.binary, .brdf,
    /// .csv) or fitted-material files (.json with a "material" field, .jsonl)
    materials: Vec<String>,
    /// Folder of measured data and descriptions: every file in it is listed, and materials may
    /// refer only to files under it
    #[arg(long, value_name = "DIR")]
    data: Option<PathBuf>,
    /// Port (0 = any free port)
    #[arg(long, default_value_t = 8787, value_parser = crate::args::whole(0, 65535), allow_negative_numbers = true)]
    port: usize,
    /// Address to listen on; anything but a loopback address exposes the explorer to the network
    #[arg(long, default_value = "127.0.0.1")]
    host: String,
    /// Environment map (lat-long .exr) for the path-traced sphere; the built-in studio by default
    #[arg(long, value_name = "FILE.exr")]
    env: Option<PathBuf>,
    /// Threads for path tracing (0 = one less than the cores)
    #[arg(long, default_value_t = 0, value_parser = crate::args::whole(0, 4096), allow_negative_numbers = true)]
    render_threads: usize,
    /// No warnings on stderr (the `listening:` line is still printed on stdout)
    #[arg(long, short)]
    quiet: bool,
}

pub fn run(a: Args) -> Result<()> {
    let ip: IpAddr = a
        .host
        .parse()
        .map_err(|_| anyhow!("--host must be an IP address such as 127.0.0.1 or ::1, got '{}'", a.host))?;
    let quiet = a.quiet;
    let config =
        brdfkit_explore::Config { materials: a.materials, data: a.data, env: a.env, render_threads: a.render_threads };
    brdfkit_explore::run(&config, SocketAddr::new(ip, a.port as u16), |addr| {
        if !quiet && !brdfkit_explore::is_loopback(&addr.ip()) {
            eprintln!(
                "warning: listening on {}, which is not a loopback address: anyone who can reach it can use the explorer and read the files under --data",
                addr.ip()
            );
        }
        let mut out = std::io::stdout().lock();
        let _ = writeln!(out, "listening: http://{addr}/");
        let _ = out.flush();
    })
    .map_err(|e| anyhow!(e))
}
