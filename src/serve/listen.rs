//! The server's connections: at most [`MAX_CONNECTIONS`] at once (more wait to be accepted),
//! one request each, whose head must arrive within [`HEAD_TIMEOUT`] and fit the limits below;
//! a malformed or oversized head is refused here with the API's `{"error"}` body (hyper would
//! answer it with an empty one). Memory a request made the allocator take is handed back to the
//! system when its connection ends (one allocator arena, trimmed after every POST).
use std::io;
use std::pin::Pin;
use std::sync::Arc;
use std::task::{Context, Poll};
use std::time::Duration;

use axum::http::StatusCode;
use axum::Router;
use hyper_util::rt::{TokioIo, TokioTimer};
use hyper_util::service::TowerToHyperService;
use tokio::io::{AsyncRead, AsyncReadExt, AsyncWrite, AsyncWriteExt, ReadBuf};
use tokio::net::{TcpListener, TcpStream};
use tokio::sync::Semaphore;

/// Most connections served at once; the next ones wait in the listen queue. Idle ones end
/// within [`HEAD_TIMEOUT`], so descriptors cannot run out.
pub const MAX_CONNECTIONS: usize = 256;
/// Time a connection has to send its request's head (request line and headers).
pub const HEAD_TIMEOUT: Duration = Duration::from_secs(10);
/// Largest request head, bytes.
pub const MAX_HEAD_BYTES: usize = 16 << 10;
/// Longest request target (path and query), bytes.
pub const MAX_URI_BYTES: usize = 8 << 10;
/// Most header fields of a request.
pub const MAX_HEADERS: usize = 64;
/// Time a refusal written here may take to reach the client.
const REFUSAL_TIMEOUT: Duration = Duration::from_secs(5);

/// Serves `app` on `listener` until the process ends.
pub async fn serve(listener: TcpListener, app: Router) {
    let permits = Arc::new(Semaphore::new(MAX_CONNECTIONS));
    loop {
        let Ok(permit) = permits.clone().acquire_owned().await else {
            return;
        };
        let stream = match listener.accept().await {
            Ok((stream, _)) => stream,
            // Out of descriptors or a connection reset before it was accepted: the listener
            // still works, a moment later.
            Err(_) => {
                tokio::time::sleep(Duration::from_millis(100)).await;
                continue;
            }
        };
        let app = app.clone();
        tokio::spawn(async move {
            connection(stream, app).await;
            drop(permit);
        });
    }
}

/// One connection: its request's head checked, then the request served by hyper.
async fn connection(mut stream: TcpStream, app: Router) {
    let head = match tokio::time::timeout(HEAD_TIMEOUT, read_head(&mut stream)).await {
        Err(_) => {
            let message = format!(
                "the request's head did not arrive within {} s",
                HEAD_TIMEOUT.as_secs()
            );
            return refuse(stream, StatusCode::REQUEST_TIMEOUT, &message).await;
        }
        Ok(Err(Some((status, message)))) => return refuse(stream, status, &message).await,
        // The client went away, or sent nothing.
        Ok(Err(None)) => return,
        Ok(Ok(head)) => head,
    };
    let posted = head.starts_with(b"POST");
    let io = TokioIo::new(Prefixed {
        prefix: head,
        at: 0,
        inner: stream,
    });
    // Errors here are the client's (it went away, or sent a malformed body): nothing to say.
    let _ = hyper::server::conn::http1::Builder::new()
        .timer(TokioTimer::new())
        .header_read_timeout(HEAD_TIMEOUT)
        .keep_alive(false)
        .serve_connection(io, TowerToHyperService::new(app))
        .await;
    if posted {
        return_memory();
    }
}

/// Reads until the request's head is complete; the bytes read (the head and perhaps some of
/// the body). `Err(Some(..))` is a refusal to answer, `Err(None)` a connection that ended.
async fn read_head(stream: &mut TcpStream) -> Result<Vec<u8>, Option<(StatusCode, String)>> {
    let mut bytes = Vec::with_capacity(4096);
    let mut chunk = [0u8; 4096];
    loop {
        let n = stream.read(&mut chunk).await.map_err(|_| None)?;
        if n == 0 {
            return Err(None);
        }
        bytes.extend_from_slice(&chunk[..n]);
        if check_head(&bytes)? {
            return Ok(bytes);
        }
    }
}

/// Whether `bytes` hold a complete request head within the limits; a refusal if they cannot.
fn check_head(bytes: &[u8]) -> Result<bool, Option<(StatusCode, String)>> {
    let refuse = |status: StatusCode, message: String| Err(Some((status, message)));
    let request_line = bytes.split(|&b| b == b'\n').next().unwrap_or_default();
    if request_line.len() > MAX_URI_BYTES + 32 {
        return refuse(
            StatusCode::URI_TOO_LONG,
            format!("the request's path is longer than the {MAX_URI_BYTES} bytes it may have"),
        );
    }
    let mut headers = [httparse::EMPTY_HEADER; MAX_HEADERS];
    let mut request = httparse::Request::new(&mut headers);
    match request.parse(bytes) {
        Ok(httparse::Status::Complete(_)) => {
            if request.path.map_or(0, str::len) > MAX_URI_BYTES {
                return refuse(
                    StatusCode::URI_TOO_LONG,
                    format!(
                        "the request's path is longer than the {MAX_URI_BYTES} bytes it may have"
                    ),
                );
            }
            Ok(true)
        }
        Ok(httparse::Status::Partial) if bytes.len() > MAX_HEAD_BYTES => refuse(
            StatusCode::REQUEST_HEADER_FIELDS_TOO_LARGE,
            format!(
                "the request's headers are larger than the {MAX_HEAD_BYTES} bytes they may have"
            ),
        ),
        Ok(httparse::Status::Partial) => Ok(false),
        Err(httparse::Error::TooManyHeaders) => refuse(
            StatusCode::REQUEST_HEADER_FIELDS_TOO_LARGE,
            format!("the request has more than the {MAX_HEADERS} header fields it may have"),
        ),
        Err(e) => refuse(
            StatusCode::BAD_REQUEST,
            format!("not an HTTP/1 request: {e}"),
        ),
    }
}

/// Answers `status` with the API's `{"error": message}` and closes the connection.
async fn refuse(mut stream: TcpStream, status: StatusCode, message: &str) {
    let body = serde_json::json!({ "error": message }).to_string();
    let response = format!(
        "HTTP/1.1 {} {}\r\ncontent-type: application/json\r\ncontent-length: {}\r\nconnection: close\r\n\r\n{body}",
        status.as_u16(),
        status.canonical_reason().unwrap_or(""),
        body.len()
    );
    let _ = tokio::time::timeout(REFUSAL_TIMEOUT, async {
        stream.write_all(response.as_bytes()).await?;
        stream.shutdown().await
    })
    .await;
}

/// Makes every thread allocate from one arena: with glibc's default of an arena per thread, what
/// a request's threads freed stays scattered among them, and trimming returns little of it
/// (140 MB stayed after eight 8 MiB uploads, against 10 MB with one arena; tcache keeps the
/// threads from contending over it, and a design takes as long). Called before any thread is
/// started: a thread keeps the arena it first allocated from.
pub fn one_arena() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: mallopt only sets a tuning parameter of the allocator.
    unsafe {
        libc::mallopt(libc::M_ARENA_MAX, 1);
    }
}

/// Hands the memory the allocator holds free back to the system: glibc keeps what a large
/// request (an upload decoded, a picture rendered) freed in its arenas otherwise.
fn return_memory() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: malloc_trim only releases free memory; it has no preconditions.
    unsafe {
        libc::malloc_trim(0);
    }
}

/// A stream whose first bytes, already read, are served again before the rest.
struct Prefixed {
    prefix: Vec<u8>,
    at: usize,
    inner: TcpStream,
}

impl AsyncRead for Prefixed {
    fn poll_read(
        mut self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        buf: &mut ReadBuf<'_>,
    ) -> Poll<io::Result<()>> {
        let this = &mut *self;
        if this.at < this.prefix.len() {
            let n = buf.remaining().min(this.prefix.len() - this.at);
            buf.put_slice(&this.prefix[this.at..this.at + n]);
            this.at += n;
            return Poll::Ready(Ok(()));
        }
        Pin::new(&mut this.inner).poll_read(cx, buf)
    }
}

impl AsyncWrite for Prefixed {
    fn poll_write(
        mut self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        buf: &[u8],
    ) -> Poll<io::Result<usize>> {
        Pin::new(&mut self.inner).poll_write(cx, buf)
    }

    fn poll_flush(mut self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<io::Result<()>> {
        Pin::new(&mut self.inner).poll_flush(cx)
    }

    fn poll_shutdown(mut self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<io::Result<()>> {
        Pin::new(&mut self.inner).poll_shutdown(cx)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn heads_are_checked_against_their_limits() {
        assert_eq!(check_head(b"GET / HTTP/1.1\r\nHost: a\r\n\r\n"), Ok(true));
        assert_eq!(check_head(b"GET / HTTP/1.1\r\nHost: a\r\n"), Ok(false));
        let status = |head: &[u8]| check_head(head).unwrap_err().unwrap().0;
        assert_eq!(status(b"GET / HTTP/1.1\r\nHo st: a\r\n\r\n"), 400);
        let long = format!("GET /{} HTTP/1.1\r\n\r\n", "a".repeat(MAX_URI_BYTES + 1));
        assert_eq!(status(long.as_bytes()), 414);
        let many = format!(
            "GET / HTTP/1.1\r\n{}\r\n",
            "a: b\r\n".repeat(MAX_HEADERS + 1)
        );
        assert_eq!(status(many.as_bytes()), 431);
        let big = format!("GET / HTTP/1.1\r\nx: {}", "b".repeat(MAX_HEAD_BYTES));
        assert_eq!(status(big.as_bytes()), 431);
    }
}
