//! The JSON API of `softfold serve` (docs/serve.md), against the binary listening on a free
//! port of 127.0.0.1: a small design end to end, uploads too large or malformed, a second job
//! while one runs, and a design that stops when its client goes.
use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use serde_json::{json, Value};

/// A `softfold serve --port 0`, stopped when dropped.
struct Server {
    child: Child,
    address: String,
}

impl Server {
    fn start() -> Server {
        let mut child = Command::new(env!("CARGO_BIN_EXE_softfold"))
            .args(["serve", "--port", "0"])
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let mut line = String::new();
        BufReader::new(child.stderr.take().unwrap())
            .read_line(&mut line)
            .unwrap();
        let address = line
            .split("http://")
            .nth(1)
            .and_then(|rest| rest.split('/').next())
            .unwrap_or_else(|| panic!("no address in {line:?}"))
            .to_string();
        Server { child, address }
    }

    /// Sends one request and keeps the connection open for its answer.
    fn send(&self, method: &str, path: &str, body: &[u8]) -> TcpStream {
        let mut stream = TcpStream::connect(&self.address).unwrap();
        stream
            .set_read_timeout(Some(Duration::from_secs(300)))
            .unwrap();
        let head = format!(
            "{method} {path} HTTP/1.1\r\nHost: {}\r\nContent-Type: application/json\r\nContent-Length: {}\r\nConnection: close\r\n\r\n",
            self.address,
            body.len()
        );
        stream.write_all(head.as_bytes()).unwrap();
        // The server may answer (413) and close before the whole body is written.
        let _ = stream.write_all(body);
        stream
    }

    fn request(&self, method: &str, path: &str, body: &[u8]) -> Answer {
        let mut raw = Vec::new();
        self.send(method, path, body).read_to_end(&mut raw).unwrap();
        Answer::parse(&raw)
    }

    fn post_json(&self, path: &str, body: &Value) -> Answer {
        self.request("POST", path, body.to_string().as_bytes())
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

struct Answer {
    status: u16,
    body: String,
}

impl Answer {
    fn parse(raw: &[u8]) -> Answer {
        let split = raw.windows(4).position(|w| w == b"\r\n\r\n").unwrap();
        let head = String::from_utf8_lossy(&raw[..split]).to_ascii_lowercase();
        let status = head[9..12].parse().unwrap();
        let body = &raw[split + 4..];
        let body = if head.contains("transfer-encoding: chunked") {
            dechunk(body)
        } else {
            body.to_vec()
        };
        Answer {
            status,
            body: String::from_utf8(body).unwrap(),
        }
    }

    fn json(&self) -> Value {
        serde_json::from_str(&self.body).unwrap_or_else(|e| panic!("{e}: {}", self.body))
    }

    /// The `{"error": ...}` of a refused request.
    fn error(&self) -> String {
        self.json()["error"].as_str().unwrap().to_string()
    }

    /// The server-sent events of the body: (event name, data).
    fn events(&self) -> Vec<(String, Value)> {
        self.body
            .split("\n\n")
            .filter_map(|block| {
                let field = |name: &str| {
                    block
                        .lines()
                        .find_map(|l| l.strip_prefix(name).map(str::trim).map(String::from))
                };
                Some((
                    field("event:")?,
                    serde_json::from_str(&field("data:")?).unwrap(),
                ))
            })
            .collect()
    }
}

fn dechunk(mut body: &[u8]) -> Vec<u8> {
    let mut out = Vec::new();
    loop {
        let end = body.windows(2).position(|w| w == b"\r\n").unwrap();
        let size =
            usize::from_str_radix(std::str::from_utf8(&body[..end]).unwrap().trim(), 16).unwrap();
        if size == 0 {
            return out;
        }
        out.extend_from_slice(&body[end + 2..end + 2 + size]);
        body = &body[end + 2 + size + 2..];
    }
}

/// A search small enough for a test: one magnet force, few candidates.
fn small_search(cells: usize) -> Value {
    json!({
        "max_cells": cells, "population": 8, "generations": 3, "magnet_forces_n": [1.5],
        "screen_candidates": 2, "refine_rounds": 0, "verify_candidates": 1,
        "verify_refine_rounds": 0
    })
}

fn upload(name: &str, bytes: &[u8]) -> Value {
    use base64::Engine;
    let data = base64::engine::general_purpose::STANDARD.encode(bytes);
    json!({ "target": { "file": { "name": name, "base64": data } } })
}

#[test]
fn a_small_design_streams_its_progress_and_result() {
    let server = Server::start();
    let started = Instant::now();
    let request = json!({ "target": { "builtin": "arc" }, "parameters": small_search(8) });
    let answer = server.post_json("/api/designs", &request);
    assert_eq!(answer.status, 200, "{}", answer.body);
    let events = answer.events();
    let stage = |stage: &str| {
        events
            .iter()
            .filter(|(name, data)| name == "progress" && data["stage"] == stage)
            .map(|(_, data)| data)
            .collect::<Vec<_>>()
    };
    let generations: Vec<_> = stage("search").iter().map(|p| &p["done"]).collect();
    assert_eq!(
        generations.last().unwrap().as_u64(),
        Some(3),
        "{generations:?}"
    );
    for name in ["screening", "verification"] {
        let last = *stage(name).last().expect(name);
        assert_eq!(last["done"], last["total"], "{last}");
        assert!(last["steps"].as_u64().unwrap() > 0, "{last}");
    }
    let (name, result) = events.last().unwrap();
    assert_eq!(name, "result", "{result}");
    let design = &result["design"];
    assert_eq!(design["softfold_design"], 1);
    assert_eq!(design["target"]["name"], "arc");
    assert_eq!(design["cells"], result["sequence"]["cells"]);
    assert!(design["verification"]["hausdorff_pitch"]
        .as_f64()
        .unwrap()
        .is_finite());
    assert_eq!(
        design["fabrication"].as_array().unwrap().len(),
        design["cells"].as_array().unwrap().len()
    );
    // design.json's warnings are objects of a kind; the page gets each one worded.
    let (objects, words) = (
        design["warnings"].as_array().unwrap(),
        result["warnings"].as_array().unwrap(),
    );
    assert_eq!(objects.len(), words.len(), "{objects:?} / {words:?}");
    assert!(objects.iter().all(|w| w["kind"].is_string()), "{objects:?}");
    for (object, words) in objects.iter().zip(words) {
        assert_eq!(object["kind"], words["kind"]);
        let text = words["text"].as_str().unwrap();
        assert!(!text.contains("target's units"), "{text}");
        assert!(words["marks"].is_array(), "{words}");
    }
    let overlay = result["overlay_svg"].as_str().unwrap();
    assert!(overlay.starts_with("<svg"));
    // A legend entry for every mark the overlay draws (its colours are the overlay's).
    let legend: Vec<&str> = result["legend"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["swatch"].as_str().unwrap())
        .collect();
    for (mark, colour) in [("cross", "stroke=\"#141414\""), ("ring", "#e6550d")] {
        assert!(
            !overlay.contains(colour) || legend.contains(&mark),
            "{mark}: {legend:?}"
        );
    }
    assert!(["area", "cell", "line", "circle"]
        .iter()
        .all(|m| legend.contains(m)));
    // The frames end on the overlay's chain, in the overlay's frame.
    let frames = result["frames_svg"].as_array().unwrap();
    assert!(frames.len() > 2);
    let first_cell = |svg: &str| {
        svg.split("<polygon points=\"")
            .nth(1)
            .map(|s| s.split('"').next().unwrap().to_string())
    };
    assert_eq!(
        first_cell(frames.last().unwrap().as_str().unwrap()),
        first_cell(overlay)
    );
    eprintln!("design of arc: {:.1} s", started.elapsed().as_secs_f64());
}

#[test]
fn a_drawn_polyline_is_a_target() {
    let server = Server::start();
    let points: Vec<[f64; 2]> = (0..12).map(|k| [k as f64 * 10.0, (k * k) as f64]).collect();
    let request = json!({
        "target": { "polyline": { "points": points, "closed": false } },
        "parameters": small_search(5)
    });
    let answer = server.post_json("/api/designs", &request);
    let (name, result) = answer.events().pop().unwrap();
    assert_eq!(name, "result", "{result}");
    assert_eq!(result["design"]["target"]["name"], "drawn stroke");
}

#[test]
fn an_uploaded_svg_is_a_target_named_by_its_file() {
    let server = Server::start();
    let svg = std::fs::read(concat!(env!("CARGO_MANIFEST_DIR"), "/targets/arc.svg")).unwrap();
    let mut request = upload("my arc.svg", &svg);
    request["parameters"] = small_search(8);
    let (name, result) = server
        .post_json("/api/designs", &request)
        .events()
        .pop()
        .unwrap();
    assert_eq!(name, "result", "{result}");
    assert_eq!(result["design"]["target"]["name"], "my_arc.svg");
}

#[test]
fn an_oversized_upload_is_refused_with_413() {
    let server = Server::start();
    // Past the decoded limit, within the body limit: refused after decoding.
    let answer = server.post_json("/api/designs", &upload("big.png", &vec![0; (8 << 20) + 1]));
    assert_eq!(answer.status, 413, "{}", answer.body);
    assert!(answer.error().contains("8 MiB"), "{}", answer.error());
    // Past the body limit: refused before reading it.
    let answer = server.post_json("/api/designs", &upload("bigger.svg", &vec![b' '; 12 << 20]));
    assert_eq!(answer.status, 413, "{}", answer.body);
    assert!(answer.error().contains("8 MiB"), "{}", answer.error());
}

#[test]
fn malformed_input_is_refused_with_the_librarys_message() {
    let server = Server::start();
    let answer = server.post_json("/api/designs", &upload("broken.svg", b"<svg><path d="));
    assert_eq!(answer.status, 422, "{}", answer.body);
    let error = answer.error();
    assert!(
        error.starts_with("broken.svg: not a valid SVG file"),
        "{error}"
    );
    assert!(
        !error.contains("softfold-serve-"),
        "names the temporary file: {error}"
    );

    let answer = server.post_json(
        "/api/designs",
        &json!({ "target": { "builtin": "/etc/passwd" } }),
    );
    assert_eq!(answer.status, 422);
    assert!(
        answer.error().contains("unknown built-in target"),
        "{}",
        answer.error()
    );

    let answer = server.request("POST", "/api/designs", b"{\"target\": ");
    assert_eq!(answer.status, 400);
    assert!(
        answer.error().starts_with("not a valid request"),
        "{}",
        answer.error()
    );

    let bad_config = json!({ "target": { "builtin": "arc" }, "parameters": { "population": 0 } });
    let answer = server.post_json("/api/designs", &bad_config);
    assert_eq!(answer.status, 422);
    assert!(
        answer.error().starts_with("invalid design parameters"),
        "{}",
        answer.error()
    );

    let answer = server.post_json("/api/simulations", &json!({ "cells": [] }));
    assert_eq!(answer.status, 422);
    assert!(answer.error().contains("no cells"), "{}", answer.error());

    assert_eq!(server.request("GET", "/api/nothing", b"").status, 404);
}

/// A fold short enough to poll with: refused while a design runs.
fn short_fold() -> Value {
    json!({
        "cells": [{ "type": "A", "softness": "mid" }, { "type": "B", "softness": "mid" }],
        "sim": { "fold_steps": 60 }
    })
}

#[test]
fn one_job_at_a_time_and_a_dropped_design_stops() {
    let server = Server::start();
    // The default search of E: minutes of work if it were not stopped.
    let request = json!({ "target": { "builtin": "E" } });
    let mut stream =
        BufReader::new(server.send("POST", "/api/designs", request.to_string().as_bytes()));
    read_until(&mut stream, |line| line.starts_with("event: progress"));

    let answer = server.post_json("/api/designs", &json!({ "target": { "builtin": "arc" } }));
    assert_eq!(answer.status, 409, "{}", answer.body);
    // Previews and limits need no job slot.
    let preview = server.post_json("/api/previews", &json!({ "target": { "builtin": "L" } }));
    assert_eq!(preview.status, 200, "{}", preview.body);
    assert!(
        answer.error().contains("already running"),
        "{}",
        answer.error()
    );
    assert_eq!(
        server.post_json("/api/simulations", &short_fold()).status,
        409
    );

    // Dropped in the screening, inside its folds.
    read_until(&mut stream, |line| {
        line.contains("\"stage\":\"screening\"") && !line.contains("\"steps\":0,")
    });
    drop(stream);
    eprintln!(
        "the design stopped {:.1} s after its client left",
        free_again(&server).as_secs_f64()
    );
}

/// The next line of a design's stream that `wanted` says is.
fn read_until(stream: &mut BufReader<TcpStream>, wanted: impl Fn(&str) -> bool) -> String {
    let mut line = String::new();
    while !wanted(&line) {
        line.clear();
        assert!(
            stream.read_line(&mut line).unwrap() > 0,
            "the design ended early"
        );
    }
    line
}

/// How long the server, just left by a design's client, takes to fold again: at most 3 s.
fn free_again(server: &Server) -> Duration {
    let dropped = Instant::now();
    loop {
        let answer = server.post_json("/api/simulations", &short_fold());
        if answer.status == 200 {
            assert!(answer.json()["steps"].as_u64().unwrap() > 0);
            return dropped.elapsed();
        }
        assert_eq!(answer.status, 409, "{}", answer.body);
        assert!(
            dropped.elapsed() < Duration::from_secs(3),
            "the design went on for 3 s after its client left"
        );
        std::thread::sleep(Duration::from_millis(200));
    }
}

#[test]
fn requests_are_refused_naming_the_field() {
    let server = Server::start();
    let answer = server.post_json(
        "/api/designs",
        &json!({ "target": { "builtin": "L", "x": 1 } }),
    );
    assert_eq!(answer.status, 400, "{}", answer.body);
    assert!(
        answer.error().contains("target must have exactly one of"),
        "{}",
        answer.error()
    );
    let answer = server.post_json(
        "/api/designs",
        &json!({ "target": { "builtin": "L" }, "parameters": { "max_cells": null } }),
    );
    assert_eq!(answer.status, 400);
    assert!(
        answer
            .error()
            .contains("parameters.max_cells: invalid type: null"),
        "{}",
        answer.error()
    );
    // The API's limits, as the page reads them.
    let limits = server.request("GET", "/api/limits", b"").json();
    assert_eq!(limits["design"]["population"]["min"], 2.0);
    assert_eq!(limits["design"]["max_cells"]["max"], 64.0);
    let bad_population =
        json!({ "target": { "builtin": "arc" }, "parameters": { "population": 1 } });
    assert_eq!(
        server.post_json("/api/designs", &bad_population).status,
        422
    );
    // A cell numbered as the page's rows: the second.
    let sequence = json!({ "cells": [
        { "type": "A", "softness": "mid" }, { "type": "B", "softness": 99.0 }
    ] });
    let answer = server.post_json("/api/simulations", &sequence);
    assert_eq!(answer.status, 422);
    assert!(
        answer.error().starts_with("invalid sequence: cell 2:"),
        "{}",
        answer.error()
    );
    // A known path with another method: 405, as docs/serve.md says.
    assert_eq!(server.request("GET", "/api/designs", b"").status, 405);
    assert_eq!(server.request("GET", "/favicon.svg", b"").status, 200);
}

#[test]
fn a_preview_shows_the_cells_before_the_design() {
    let server = Server::start();
    let preview = server
        .post_json("/api/previews", &json!({ "target": { "builtin": "L" } }))
        .json();
    let cells = preview["cells"].as_u64().unwrap();
    let [fewest, most] = [0, 1].map(|i| preview["tried"][i].as_u64().unwrap());
    assert!(fewest <= cells && cells <= most, "{preview}");
    assert!(preview["svg"].as_str().unwrap().starts_with("<svg"));
    // Too thin for the cells allowed: how many it needs, and no cell counts to try.
    let thin = server
        .post_json(
            "/api/previews",
            &json!({ "target": { "builtin": "L" }, "parameters": { "max_cells": 3 } }),
        )
        .json();
    assert!(
        thin["tried"].is_null() && thin["cells"].as_u64().unwrap() > 3,
        "{thin}"
    );
    let answer = server.post_json(
        "/api/designs",
        &json!({ "target": { "builtin": "L" }, "parameters": { "max_cells": 3 } }),
    );
    assert_eq!(answer.status, 422);
    assert!(
        answer.error().contains("times thicker"),
        "{}",
        answer.error()
    );
}

/// Every `timing` object of a design.json taken out: the only thing two runs may differ in.
fn without_timing(mut value: Value) -> Value {
    fn strip(v: &mut Value) {
        match v {
            Value::Object(map) => {
                map.remove("timing");
                map.values_mut().for_each(strip);
            }
            Value::Array(items) => items.iter_mut().for_each(strip),
            _ => {}
        }
    }
    strip(&mut value);
    value
}

/// A picture of two bars, a shape each (as tests/design_chains.rs draws them).
fn two_bars_png(path: &std::path::Path) -> Vec<u8> {
    let img = image::GrayImage::from_fn(160, 120, |x, y| {
        let bar = (10..100).contains(&x) && (10..30).contains(&y)
            || (40..130).contains(&x) && (80..100).contains(&y);
        image::Luma([if bar { 0 } else { 255 }])
    });
    img.save(path).unwrap();
    std::fs::read(path).unwrap()
}

/// An uploaded picture of two shapes is designed as `softfold design` designs it: two chains,
/// one per shape, reported chain by chain in the progress; its design.json is the CLI's for the
/// same picture and seed (timing aside), shown with the assembly's overlay and plan.
#[test]
fn a_picture_of_two_shapes_is_designed_as_the_cli_designs_it() {
    let dir = tempfile::tempdir().unwrap();
    let png = two_bars_png(&dir.path().join("two.png"));
    let mut parameters = small_search(8);
    parameters["seed"] = json!(3);
    std::fs::write(dir.path().join("small.json"), parameters.to_string()).unwrap();
    let cli = Command::new(env!("CARGO_BIN_EXE_softfold"))
        .current_dir(dir.path())
        .args([
            "design",
            "two.png",
            "--config",
            "small.json",
            "--out",
            "cli",
        ])
        .output()
        .unwrap();
    assert!(
        cli.status.success(),
        "{}",
        String::from_utf8_lossy(&cli.stderr)
    );
    let cli_design: Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("cli/design.json")).unwrap())
            .unwrap();

    let server = Server::start();
    let mut request = upload("two.png", &png);
    request["parameters"] = parameters;
    let answer = server.post_json("/api/designs", &request);
    assert_eq!(answer.status, 200, "{}", answer.body);
    let events = answer.events();
    // Which chain each stage is about: both shapes predicted, then both designed and verified.
    let designing: Vec<&Value> = events
        .iter()
        .filter(|(name, p)| name == "progress" && p["stage"] == "verification")
        .map(|(_, p)| &p["chain"])
        .collect();
    for shape in [1, 2] {
        assert!(
            designing.iter().any(|c| c["shape"] == shape
                && c["shapes"] == 2
                && c["designed"] == true
                && c["piece"] == format!("two.png#{shape}")),
            "{designing:?}"
        );
    }
    let (name, result) = events.last().unwrap();
    assert_eq!(name, "result", "{result}");
    let design = &result["design"];
    assert_eq!(design["chains"].as_array().unwrap().len(), 2);
    assert!(design["verification"]["within_tolerances"].is_boolean());
    assert_eq!(
        without_timing(design.clone()),
        without_timing(cli_design),
        "the page's design.json is the CLI's"
    );
    assert_eq!(result["sequences"].as_array().unwrap().len(), 2);
    for (sequence, chain) in result["sequences"]
        .as_array()
        .unwrap()
        .iter()
        .zip(design["chains"].as_array().unwrap())
    {
        assert_eq!(sequence["cells"], chain["cells"]);
    }
    let (overlay, plan) = (
        result["overlay_svg"].as_str().unwrap(),
        result["assembly_svg"].as_str().unwrap(),
    );
    assert!(overlay.starts_with("<svg") && plan.starts_with("<svg"));
    // The fold of both chains at once, frame by frame, all framed alike.
    let frames = result["frames_svg"].as_array().unwrap();
    assert!(frames.len() > 2, "{} frames", frames.len());
    let view_box = |svg: &Value| {
        let svg = svg.as_str().unwrap();
        svg.split("viewBox=\"")
            .nth(1)
            .map(|v| v.split('"').next().unwrap().to_string())
    };
    assert!(view_box(&frames[0]).is_some());
    assert!(frames.iter().all(|f| view_box(f) == view_box(&frames[0])));
    // Each chain in its colour, as the legend says.
    let legend = result["legend"].as_array().unwrap();
    let chains = legend.iter().find(|e| e["swatch"] == "chains").unwrap();
    let colours = chains["colours"].as_array().unwrap();
    assert_eq!(colours.len(), 2);
    for colour in colours {
        let colour = colour.as_str().unwrap();
        assert!(
            overlay.contains(colour) && plan.contains(colour),
            "{colour}"
        );
    }
    assert!(result["warnings"].is_array());
    assert!(
        !answer.body.contains("softfold-serve-"),
        "names the temporary file"
    );
}

/// A bar and an L, a shape each: the L's chain cannot make its corner with 0.5 N magnets (77 deg
/// asked of one cell, whose folds reach 71), and the page marks
/// that chain's warning on the assembly's overlay where the assembly lays the chain (the
/// overlay's units are the picture's pixels), not where its own design drew it.
#[test]
fn a_chains_warning_is_marked_where_the_assembly_lays_the_chain() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bar-and-l.png");
    image::GrayImage::from_fn(160, 130, |x, y| {
        let ink = (10..100).contains(&x) && (10..30).contains(&y)
            || (40..60).contains(&x) && (50..120).contains(&y)
            || (40..140).contains(&x) && (100..120).contains(&y);
        image::Luma([if ink { 0 } else { 255 }])
    })
    .save(&path)
    .unwrap();
    let server = Server::start();
    let mut request = upload("bar-and-l.png", &std::fs::read(&path).unwrap());
    let mut parameters = small_search(8);
    parameters["seed"] = json!(3);
    parameters["magnet_forces_n"] = json!([0.5]);
    request["parameters"] = parameters;
    let answer = server.post_json("/api/designs", &request);
    assert_eq!(answer.status, 200, "{}", answer.body);
    let events = answer.events();
    let (_, result) = events.last().unwrap();
    let chains = result["design"]["chains"].as_array().unwrap();
    let warnings = result["warnings"].as_array().unwrap();
    let mut marked = 0;
    for (k, chain) in chains.iter().enumerate() {
        let prefix = format!("Chain {}: ", k + 1);
        let cells: Vec<[f64; 2]> = chain["placed"]["centers_target"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| [p[0].as_f64().unwrap(), p[1].as_f64().unwrap()])
            .collect();
        let pitch = chain["target"]["pitch_target"].as_f64().unwrap();
        for w in warnings
            .iter()
            .filter(|w| w["text"].as_str().unwrap().starts_with(&prefix))
        {
            for mark in w["marks"].as_array().unwrap() {
                let (x, y) = (mark[0].as_f64().unwrap(), mark[1].as_f64().unwrap());
                let nearest = cells
                    .iter()
                    .map(|c| (c[0] - x).hypot(c[1] - y))
                    .fold(f64::INFINITY, f64::min);
                assert!(nearest < pitch, "{w} lies {nearest} from chain {}", k + 1);
                marked += 1;
            }
        }
    }
    assert!(marked > 0, "a chain's warning is marked: {warnings:?}");
}

/// The several-chain target `EPFL` is a built-in of the page; what a design of several chains
/// refuses is refused before it starts, and such a design stops when its client goes.
#[test]
fn several_chains_are_refused_up_front_and_stop_when_their_client_goes() {
    let server = Server::start();
    let targets = server.request("GET", "/api/targets", b"").json();
    assert!(
        targets
            .as_array()
            .unwrap()
            .iter()
            .any(|t| t["name"] == "EPFL"),
        "{targets}"
    );
    let too_many = json!({ "target": { "builtin": "L" }, "chains": 33 });
    let answer = server.post_json("/api/designs", &too_many);
    assert_eq!(answer.status, 422, "{}", answer.body);
    assert!(answer.error().contains("1 to 32"), "{}", answer.error());
    let hardware = json!({
        "target": { "builtin": "EPFL" }, "parameters": { "sim": { "model": "hardware" } }
    });
    let answer = server.post_json("/api/designs", &hardware);
    assert_eq!(answer.status, 422, "{}", answer.body);
    assert!(answer.error().contains("paper model"), "{}", answer.error());

    let request = json!({ "target": { "builtin": "EPFL" }, "chains": 4 });
    let mut stream =
        BufReader::new(server.send("POST", "/api/designs", request.to_string().as_bytes()));
    let line = read_until(&mut stream, |line| line.contains("\"chain\":{"));
    assert!(line.contains("\"shapes\":4"), "{line}");
    drop(stream);
    free_again(&server);
}
