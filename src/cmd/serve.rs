//! `softfold serve`: the design and simulation pages on a local HTTP server.
use std::net::{IpAddr, Ipv4Addr, SocketAddr};

use anyhow::{bail, Context, Result};

use super::workers;
use crate::serve::guard::{protect, Address};
use crate::serve::{listen, router, AppState};

#[derive(clap::Args)]
pub struct Args {
    /// Port to listen on (0: any free port, printed on stderr).
    #[arg(long, default_value_t = 8080)]
    port: u16,
    /// Address to listen on: an IP address or `localhost`. The default serves this machine
    /// only, since the page can start minute-long designs that anyone reaching it could queue.
    #[arg(long, default_value = "127.0.0.1", value_parser = bind_address)]
    bind: IpAddr,
}

/// `--bind`'s value: an IP address, or `localhost` for 127.0.0.1.
fn bind_address(text: &str) -> Result<IpAddr, String> {
    if text.eq_ignore_ascii_case("localhost") {
        return Ok(IpAddr::V4(Ipv4Addr::LOCALHOST));
    }
    text.parse()
        .map_err(|_| format!("{text:?} is not an IP address (nor localhost)"))
}

pub fn run(args: Args) -> Result<()> {
    listen::one_arena();
    let state = AppState::new(workers::pool(None)?);
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .context("cannot start the server's runtime")?;
    runtime.block_on(async {
        let address = SocketAddr::new(args.bind, args.port);
        let listener = tokio::net::TcpListener::bind(address)
            .await
            .with_context(|| format!("cannot listen on {address}"))?;
        let bound = listener.local_addr()?;
        if !bound.ip().is_loopback() {
            eprintln!(
                "warning: listening on {bound}, beyond this machine: anyone who reaches this port can start designs and folds (the server has no login); --bind 127.0.0.1 serves this machine only"
            );
        }
        eprintln!(
            "softfold serve: open {} in a browser (Ctrl-C stops the server)",
            page_address(bound)
        );
        let app = protect(router(state), Address { port: bound.port() });
        listen::serve(listener, app).await;
        bail!("the server stopped")
    })
}

/// Where to open the page served on `bound`: on this machine when it listens on every
/// address (0.0.0.0 is not an address a browser can open).
fn page_address(bound: SocketAddr) -> String {
    let ip = match bound.ip() {
        IpAddr::V4(ip) if ip.is_unspecified() => IpAddr::V4(Ipv4Addr::LOCALHOST),
        IpAddr::V6(ip) if ip.is_unspecified() => IpAddr::V6(std::net::Ipv6Addr::LOCALHOST),
        ip => ip,
    };
    format!("http://{}/", SocketAddr::new(ip, bound.port()))
}
