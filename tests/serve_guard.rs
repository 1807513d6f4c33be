//! What `softfold serve` takes from whom (docs/serve.md): requests addressed to another host
//! (DNS rebinding) or sent by another site's page are refused with 403, JSON not sent as JSON
//! with 415; malformed, oversized and slow requests are refused with `{"error"}` bodies and
//! time out; uploads are drawn within the one-job rule; memory is handed back after a large
//! request; the bind address is warned about and `localhost` taken.
use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// A `softfold serve --port 0 ARGS`, stopped when dropped, and its first line on stderr.
struct Server {
    child: Child,
    address: String,
    banner: String,
}

impl Server {
    fn start(args: &[&str]) -> Server {
        let mut child = Command::new(env!("CARGO_BIN_EXE_softfold"))
            .args(["serve", "--port", "0"])
            .args(args)
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let mut stderr = BufReader::new(child.stderr.take().unwrap());
        let mut banner = String::new();
        while !banner.contains("http://") {
            assert!(stderr.read_line(&mut banner).unwrap() > 0, "{banner}");
        }
        let address = banner
            .split("http://")
            .nth(1)
            .and_then(|rest| rest.split('/').next())
            .unwrap()
            .to_string();
        Server {
            child,
            address,
            banner,
        }
    }

    fn port(&self) -> &str {
        self.address.rsplit(':').next().unwrap()
    }

    fn connect(&self) -> TcpStream {
        let stream = TcpStream::connect(&self.address).unwrap();
        stream
            .set_read_timeout(Some(Duration::from_secs(60)))
            .unwrap();
        stream
    }

    /// Sends `raw` as it is and reads the answer: (status, body).
    fn raw(&self, raw: &[u8]) -> (u16, String) {
        let mut stream = self.connect();
        // The server may answer and close before it has read everything.
        let _ = stream.write_all(raw);
        answer(&mut stream)
    }

    /// A request with these headers (each "Name: value") and body.
    fn request(&self, method: &str, path: &str, headers: &[String], body: &[u8]) -> (u16, String) {
        let mut head = format!("{method} {path} HTTP/1.1\r\n");
        for h in headers {
            head.push_str(h);
            head.push_str("\r\n");
        }
        head.push_str(&format!("Content-Length: {}\r\n\r\n", body.len()));
        self.raw(&[head.as_bytes(), body].concat())
    }

    /// A POST of `body` from this server's own page.
    fn post(&self, path: &str, body: &str) -> (u16, String) {
        let headers = [
            format!("Host: {}", self.address),
            format!("Origin: http://{}", self.address),
            "Content-Type: application/json".to_string(),
        ];
        self.request("POST", path, &headers, body.as_bytes())
    }

    /// The server's resident memory, KiB: now (`VmRSS`) or at its peak (`VmHWM`).
    fn memory_kib(&self, field: &str) -> u64 {
        let status = std::fs::read_to_string(format!("/proc/{}/status", self.child.id())).unwrap();
        status
            .lines()
            .find_map(|l| l.strip_prefix(field))
            .and_then(|v| {
                v.trim_start_matches(':')
                    .trim()
                    .trim_end_matches("kB")
                    .trim()
                    .parse()
                    .ok()
            })
            .unwrap()
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Reads an answer to its end: (status, body), a chunked body joined.
fn answer(stream: &mut TcpStream) -> (u16, String) {
    let mut raw = Vec::new();
    let _ = stream.read_to_end(&mut raw);
    let text = String::from_utf8_lossy(&raw).into_owned();
    let status = text.get(9..12).and_then(|s| s.parse().ok()).unwrap_or(0);
    let (head, body) = text.split_once("\r\n\r\n").unwrap_or((&text, ""));
    let body = if head
        .to_ascii_lowercase()
        .contains("transfer-encoding: chunked")
    {
        dechunk(body)
    } else {
        body.to_string()
    };
    (status, body)
}

fn dechunk(mut body: &str) -> String {
    let mut out = String::new();
    while let Some((size, rest)) = body.split_once("\r\n") {
        let size = usize::from_str_radix(size.trim(), 16).unwrap_or(0);
        if size == 0 || rest.len() < size {
            break;
        }
        out.push_str(&rest[..size]);
        body = rest[size..].trim_start_matches("\r\n");
    }
    out
}

/// The `error` of a refusal's JSON body.
fn error_of(body: &str) -> String {
    let value: serde_json::Value =
        serde_json::from_str(body).unwrap_or_else(|e| panic!("{e}: {body:?}"));
    value["error"].as_str().unwrap().to_string()
}

const SHORT_FOLD: &str = r#"{"cells": [{"type": "A", "softness": "mid"}, {"type": "B", "softness": "mid"}], "sim": {"membrane_bodies": 16, "fold_steps": 60, "measure_steps": 10}}"#;

#[test]
fn other_sites_cannot_drive_the_server() {
    let server = Server::start(&[]);
    let own_host = format!("Host: {}", server.address);
    let json = "Content-Type: application/json".to_string();
    // A cross-site form post: text/plain and a foreign Origin, as in the report.
    let (status, body) = server.request(
        "POST",
        "/api/simulations",
        &[
            own_host.clone(),
            "Origin: http://evil.example".into(),
            "Content-Type: text/plain".into(),
        ],
        SHORT_FOLD.as_bytes(),
    );
    assert_eq!(status, 403, "{body}");
    assert!(error_of(&body).contains("another site"), "{body}");
    // Another port of this machine is another site too, and so is a sandboxed page.
    for origin in ["http://127.0.0.1:1", "null"] {
        let headers = [own_host.clone(), format!("Origin: {origin}"), json.clone()];
        let (status, body) =
            server.request("POST", "/api/simulations", &headers, SHORT_FOLD.as_bytes());
        assert_eq!(status, 403, "{origin}: {body}");
    }
    // DNS rebinding: the attacker's name, resolved to this machine.
    let rebound = format!("Host: evil.example:{}", server.port());
    let (status, body) = server.request("GET", "/api/defaults", &[rebound], b"");
    assert_eq!(status, 403, "{body}");
    assert!(error_of(&body).contains("not to this server"), "{body}");
    // JSON must say it is JSON, even from the server's own page.
    let headers = [own_host.clone(), "Content-Type: text/plain".to_string()];
    let (status, body) =
        server.request("POST", "/api/simulations", &headers, SHORT_FOLD.as_bytes());
    assert_eq!(status, 415, "{body}");
    assert!(error_of(&body).contains("application/json"), "{body}");
    // The server's own page, by IP or by localhost, is served.
    let (status, body) = server.post("/api/simulations", SHORT_FOLD);
    assert_eq!(status, 200, "{body}");
    let localhost = format!("Host: localhost:{}", server.port());
    assert_eq!(server.request("GET", "/", &[localhost], b"").0, 200);
}

#[test]
fn every_refusal_is_json() {
    let server = Server::start(&[]);
    let host = format!("Host: {}", server.address);
    let long_path = format!("/{}", "a".repeat(9 << 10));
    let many_headers: Vec<String> = (0..100).map(|i| format!("x-{i}: y")).collect();
    let cases: Vec<(Vec<u8>, u16, &str)> = vec![
        (
            format!("GET /api/designs HTTP/1.1\r\n{host}\r\n\r\n").into_bytes(),
            405,
            "GET is not allowed on /api/designs",
        ),
        (
            b"BROKEN\x01 / HTTP/1.1\r\n\r\n".to_vec(),
            400,
            "not an HTTP/1 request",
        ),
        (
            format!("GET {long_path} HTTP/1.1\r\n{host}\r\n\r\n").into_bytes(),
            414,
            "path is longer than",
        ),
        (
            format!(
                "GET / HTTP/1.1\r\n{host}\r\n{}\r\n\r\n",
                many_headers.join("\r\n")
            )
            .into_bytes(),
            431,
            "header fields",
        ),
        (
            format!("GET /nothing HTTP/1.1\r\n{host}\r\n\r\n").into_bytes(),
            404,
            "no such page",
        ),
    ];
    for (raw, status, message) in cases {
        let (got, body) = server.raw(&raw);
        assert_eq!(got, status, "{body}");
        assert!(error_of(&body).contains(message), "{status}: {body}");
    }
    // A body over the limit, with no upload in it: the message does not speak of one.
    let big = format!("{{\"cells\": [], \"x\": \"{}\"}}", "a".repeat(11 << 20));
    let (status, body) = server.post("/api/simulations", &big);
    assert_eq!(status, 413, "{body}");
    let error = error_of(&body);
    assert!(error.starts_with("the request is larger than"), "{error}");
    // An upload's name of 10 MB is cut short, in the answer too.
    let name = format!("{}.svg", "n".repeat(10 << 20));
    let upload =
        serde_json::json!({ "target": { "file": { "name": name, "base64": "PHN2Zz4=" } } });
    let (status, body) = server.post("/api/designs", &upload.to_string());
    assert_eq!(status, 422, "{}", &body[..body.len().min(300)]);
    assert!(body.len() < 1000, "{} bytes", body.len());
}

/// A connection that sends nothing, or half a head, or half a body, is closed at its deadline
/// with a 408, and the server answers others meanwhile.
#[test]
fn idle_and_half_sent_connections_time_out() {
    let server = Server::start(&[]);
    let started = Instant::now();
    let idle = server.connect();
    let mut half_head = server.connect();
    half_head.write_all(b"GET / HTTP/1.1\r\nHost: ").unwrap();
    let mut half_body = server.connect();
    let head = format!(
        "POST /api/simulations HTTP/1.1\r\nHost: {}\r\nContent-Type: application/json\r\nContent-Length: 1000\r\n\r\n{{",
        server.address
    );
    half_body.write_all(head.as_bytes()).unwrap();
    let host = format!("Host: {}", server.address);
    assert_eq!(server.request("GET", "/api/targets", &[host], b"").0, 200);
    for mut stream in [idle, half_head] {
        let (status, body) = answer(&mut stream);
        assert_eq!(status, 408, "{body}");
        assert!(error_of(&body).contains("within 10 s"), "{body}");
    }
    let (status, body) = answer(&mut half_body);
    assert_eq!(status, 408, "{body}");
    assert!(
        error_of(&body).contains("body did not arrive within 20 s"),
        "{body}"
    );
    let waited = started.elapsed();
    assert!(waited < Duration::from_secs(35), "closed after {waited:?}");
}

/// Memory taken by a large upload is handed back once it is done.
#[test]
fn a_large_uploads_memory_is_returned() {
    use base64::Engine;
    let server = Server::start(&[]);
    let before = server.memory_kib("VmRSS");
    // An 8 MiB path of tiny segments: a large drawing to decode and draw, quickly refused.
    let mut d = String::from("M10 10");
    while d.len() < 7 << 20 {
        d.push_str(" l0.3 0.01 l0.3 -0.01");
    }
    let svg = format!(
        r##"<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 300000 100"><path d="{d}" stroke="#000" stroke-width="20" fill="none"/></svg>"##
    );
    let data = base64::engine::general_purpose::STANDARD.encode(svg);
    let request = serde_json::json!({
        "target": { "file": { "name": "big.svg", "base64": data } },
        "parameters": { "max_cells": 1 }
    })
    .to_string();
    let (status, body) = server.post("/api/designs", &request);
    assert_eq!(status, 422, "{}", &body[..body.len().min(300)]);
    std::thread::sleep(Duration::from_millis(500));
    let (after, peak) = (server.memory_kib("VmRSS"), server.memory_kib("VmHWM"));
    eprintln!(
        "resident memory before the upload {before} KiB, at its peak {peak} KiB, after {after} KiB"
    );
    // Kept by glibc's arenas, it was 45 MB more; 60 MB more after eight of them.
    assert!(
        after < before + (16 << 10),
        "{after} KiB after the upload, {before} KiB before"
    );
}

#[test]
fn a_bind_beyond_this_machine_is_warned_about() {
    let open = Server::start(&["--bind", "0.0.0.0"]);
    assert!(
        open.banner.contains("warning: listening on 0.0.0.0:"),
        "{}",
        open.banner
    );
    assert!(
        open.banner.contains("open http://127.0.0.1:"),
        "{}",
        open.banner
    );
    let local = Server::start(&["--bind", "localhost"]);
    assert!(!local.banner.contains("warning"), "{}", local.banner);
    assert!(
        local.banner.contains("http://127.0.0.1:"),
        "{}",
        local.banner
    );
}

/// Polls with a short fold until the server takes it (200), refused meanwhile (409); how long
/// that took.
fn until_free(server: &Server) -> Duration {
    let started = Instant::now();
    loop {
        let (status, body) = server.post("/api/simulations", SHORT_FOLD);
        if status == 200 {
            return started.elapsed();
        }
        assert_eq!(status, 409, "{body}");
        assert!(started.elapsed() < Duration::from_secs(30), "still busy");
        std::thread::sleep(Duration::from_millis(50));
    }
}

/// A job of any kind stops within 3 s of its client going: a long fold, and a design in each
/// of its stages (the search, and the folds of screening and verification).
#[test]
fn a_cancelled_job_stops_within_3_s() {
    let server = Server::start(&[]);
    let head = |path: &str, body: &str| {
        format!(
            "POST {path} HTTP/1.1\r\nHost: {}\r\nContent-Type: application/json\r\nContent-Length: {}\r\n\r\n{body}",
            server.address,
            body.len()
        )
    };
    // Minutes of folding: 16 cells at the reference resolution for 100,000 steps.
    let cells = vec![r#"{"type": "A", "softness": "mid"}"#; 16].join(", ");
    let long_fold = format!(r#"{{"cells": [{cells}], "sim": {{"fold_steps": 100000}}}}"#);
    let mut stream = server.connect();
    stream
        .write_all(head("/api/simulations", &long_fold).as_bytes())
        .unwrap();
    std::thread::sleep(Duration::from_secs(1));
    assert_eq!(server.post("/api/simulations", SHORT_FOLD).0, 409);
    drop(stream);
    let stopped = until_free(&server);
    eprintln!(
        "the fold stopped {:.2} s after its client left",
        stopped.as_secs_f64()
    );
    assert!(stopped < Duration::from_secs(3), "{stopped:?}");
    for stage in ["search", "screening", "verification"] {
        let mut stream = server.connect();
        // A small search, so that screening and verification come soon; their folds are
        // those of any design of E.
        let design = r#"{"target": {"builtin": "E"}, "parameters": {"population": 8, "generations": 2,
            "magnet_forces_n": [1.5], "screen_candidates": 2, "refine_rounds": 0,
            "verify_candidates": 1, "verify_refine_rounds": 0}}"#;
        stream
            .write_all(head("/api/designs", design).as_bytes())
            .unwrap();
        let mut events = BufReader::new(stream);
        let mut line = String::new();
        while !(line.starts_with("data:") && line.contains(&format!("\"stage\":\"{stage}\""))) {
            line.clear();
            assert!(
                events.read_line(&mut line).unwrap() > 0,
                "ended before {stage}"
            );
        }
        drop(events);
        let stopped = until_free(&server);
        eprintln!(
            "the design stopped {:.2} s after its client left in its {stage}",
            stopped.as_secs_f64()
        );
        assert!(stopped < Duration::from_secs(3), "{stage}: {stopped:?}");
    }
}
