//! `softfold serve`: the design and simulation pages on a local HTTP server.
use std::net::{IpAddr, Ipv4Addr, SocketAddr};

use anyhow::{Context, Result};

use super::workers;
use crate::serve::{router, AppState};

#[derive(clap::Args)]
pub struct Args {
    /// Port to listen on (0: any free port, printed on stderr).
    #[arg(long, default_value_t = 8080)]
    port: u16,
    /// Address to listen on; the default serves this machine only, since the page can start
    /// minute-long designs that anyone reaching it could queue.
    #[arg(long, default_value_t = IpAddr::V4(Ipv4Addr::LOCALHOST))]
    bind: IpAddr,
}

pub fn run(args: Args) -> Result<()> {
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
        eprintln!("softfold serve: open http://{bound}/ in a browser (Ctrl-C stops the server)");
        axum::serve(listener, router(state))
            .await
            .context("the server stopped")
    })
}
