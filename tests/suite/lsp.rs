//! `rlscript lsp` driven as an editor drives it: JSON-RPC messages with `Content-Length`
//! framing over the real binary's stdin and stdout. Initialize, open a file with a mistake,
//! get its diagnostics at the right range, fix it, get them cleared; then hover, completion,
//! definition, symbols, formatting and code actions, each answer snapshotted.

use std::io::{BufRead, BufReader, Write};
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::mpsc::{Receiver, channel};
use std::time::Duration;

use insta::assert_json_snapshot;
use insta_cmd::get_cargo_bin;
use serde_json::{Value, json};

/// How long any answer may take before the test fails instead of hanging.
const TIMEOUT: Duration = Duration::from_secs(60);

const URI: &str = "file:///project/walk.rlgrid";

/// A scenario with a mistake on line 7 (0-based 6): `flor`.
const BAD: &str = "scenario \"walk\"
grid {
  S . . .
  . # . G
}
tiles {
  . flor
  S start
  \"#\" wall
  G goal reward 1
}
step reward -1
learner q {
  algorithm q-learning
  exploration epsilon-greedy 0.1
  episodes 200
  seed 1
}
expect q path reaches goal
expect optimal value at (1, 3) == 0
";

fn fixed() -> String {
    BAD.replace(". flor", ". floor")
}

/// The server process and what it has sent and not yet been read.
struct Client {
    child: Child,
    stdin: ChildStdin,
    messages: Receiver<Value>,
    /// Notifications read while waiting for a response.
    notifications: Vec<Value>,
    next_id: i64,
}

impl Client {
    fn start() -> Client {
        let mut child = Command::new(get_cargo_bin("rlscript"))
            .arg("lsp")
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let stdin = child.stdin.take().unwrap();
        let stdout = child.stdout.take().unwrap();
        let (tx, messages) = channel();
        std::thread::spawn(move || {
            let mut reader = BufReader::new(stdout);
            while let Some(message) = read_message(&mut reader) {
                if tx.send(message).is_err() {
                    break;
                }
            }
        });
        let mut client = Client {
            child,
            stdin,
            messages,
            notifications: Vec::new(),
            next_id: 1,
        };
        let init = client.request(
            "initialize",
            json!({ "processId": null, "rootUri": null, "capabilities": {} }),
        );
        assert!(
            init["capabilities"]["hoverProvider"] == json!(true),
            "{init}"
        );
        client.notify("initialized", json!({}));
        client
    }

    fn send(&mut self, message: &Value) {
        let body = message.to_string();
        write!(self.stdin, "Content-Length: {}\r\n\r\n{body}", body.len()).unwrap();
        self.stdin.flush().unwrap();
    }

    fn notify(&mut self, method: &str, params: Value) {
        self.send(&json!({ "jsonrpc": "2.0", "method": method, "params": params }));
    }

    /// Send a request and wait for its response's `result`.
    fn request(&mut self, method: &str, params: Value) -> Value {
        let id = self.next_id;
        self.next_id += 1;
        self.send(&json!({ "jsonrpc": "2.0", "id": id, "method": method, "params": params }));
        loop {
            let message = self.messages.recv_timeout(TIMEOUT).expect("no response");
            if message["id"] == json!(id) {
                assert!(message.get("error").is_none(), "{message}");
                return message["result"].clone();
            }
            self.notifications.push(message);
        }
    }

    /// The next diagnostics published.
    fn diagnostics(&mut self) -> Value {
        if let Some(i) = self
            .notifications
            .iter()
            .position(|n| n["method"] == "textDocument/publishDiagnostics")
        {
            return self.notifications.remove(i)["params"].clone();
        }
        loop {
            let message = self.messages.recv_timeout(TIMEOUT).expect("no diagnostics");
            if message["method"] == "textDocument/publishDiagnostics" {
                return message["params"].clone();
            }
        }
    }

    fn open(&mut self, text: &str) -> Value {
        self.notify(
            "textDocument/didOpen",
            json!({ "textDocument": { "uri": URI, "languageId": "rlgrid", "version": 1, "text": text } }),
        );
        self.diagnostics()
    }

    /// A request at a 0-based line and UTF-16 column of the open file.
    fn at(&mut self, method: &str, line: u32, character: u32) -> Value {
        self.request(
            method,
            json!({ "textDocument": { "uri": URI }, "position": { "line": line, "character": character } }),
        )
    }

    /// Shut down as a client does; the server must exit with 0.
    fn stop(mut self) {
        assert_eq!(self.request("shutdown", Value::Null), Value::Null);
        self.notify("exit", Value::Null);
        drop(self.stdin);
        let status = self.child.wait().unwrap();
        assert_eq!(status.code(), Some(0));
    }
}

/// One framed message, or `None` at the end of the stream.
fn read_message(reader: &mut impl BufRead) -> Option<Value> {
    let mut length = None;
    loop {
        let mut header = String::new();
        if reader.read_line(&mut header).ok()? == 0 {
            return None;
        }
        let header = header.trim_end();
        if header.is_empty() {
            break;
        }
        if let Some(n) = header.strip_prefix("Content-Length: ") {
            length = n.parse::<usize>().ok();
        }
    }
    let mut body = vec![0; length?];
    reader.read_exact(&mut body).ok()?;
    serde_json::from_slice(&body).ok()
}

#[test]
fn diagnostics_on_open_at_the_range_then_cleared_by_the_fix() {
    let mut client = Client::start();
    let published = client.open(BAD);
    assert_eq!(published["uri"], URI);
    let range = &published["diagnostics"][0]["range"];
    assert_eq!(
        *range,
        json!({ "start": { "line": 6, "character": 4 }, "end": { "line": 6, "character": 8 } })
    );
    assert_json_snapshot!("diagnostics", published);
    client.notify(
        "textDocument/didChange",
        json!({ "textDocument": { "uri": URI, "version": 2 }, "contentChanges": [{ "text": fixed() }] }),
    );
    let cleared = client.diagnostics();
    assert_eq!(cleared["diagnostics"], json!([]), "{cleared}");
    client.stop();
}

#[test]
fn hover_on_a_cell_a_setting_an_algorithm_a_reference_and_a_learner() {
    let mut client = Client::start();
    client.open(&fixed());
    let hovers: Vec<Value> = [
        (3, 8),  // `G` in the grid
        (3, 4),  // `#` in the grid
        (13, 3), // `algorithm`
        (13, 14), // `q-learning`
        (14, 16), // `epsilon-greedy`
        (11, 2), // `step reward`
        (8, 7),  // the kind `wall`
        (19, 25), // `(1, 3)`
        (18, 7), // the learner `q` in an expect
    ]
    .into_iter()
    .map(|(line, character)| {
        let hover = client.at("textDocument/hover", line, character);
        json!({ "at": [line, character], "hover": hover["contents"]["value"], "range": hover["range"] })
    })
    .collect();
    assert!(hovers.iter().all(|h| h["hover"].is_string()), "{hovers:?}");
    assert_json_snapshot!("hover", hovers);
    client.stop();
}

#[test]
fn completion_of_statements_settings_names_forms_and_actions() {
    let mut client = Client::start();
    let mut text = fixed();
    text.push_str("\nexpect \nexpect q \nexpect q action at (0, 0) is \n");
    client.open(&text);
    let labels = |client: &mut Client, line, character| -> Vec<String> {
        let items = client.at("textDocument/completion", line, character);
        items
            .as_array()
            .unwrap()
            .iter()
            .map(|i| i["label"].as_str().unwrap().to_owned())
            .collect()
    };
    let completions = json!({
        "line start": labels(&mut client, 11, 0),
        "learner block": labels(&mut client, 16, 2),
        "after algorithm": labels(&mut client, 13, 12),
        "after exploration": labels(&mut client, 14, 14),
        "tile kind": labels(&mut client, 8, 6),
        "after expect": labels(&mut client, 21, 7),
        "after expect q": labels(&mut client, 22, 9),
        "after action at ... is": labels(&mut client, 23, 29),
    });
    assert!(
        completions["after algorithm"]
            .as_array()
            .unwrap()
            .contains(&json!("sarsa"))
    );
    assert!(
        completions["after expect"]
            .as_array()
            .unwrap()
            .contains(&json!("q"))
    );
    assert_json_snapshot!("completion", completions);
    client.stop();
}

#[test]
fn definition_symbols_formatting_and_quick_fix() {
    let mut client = Client::start();
    client.open(&fixed().replace("  . # . G", "  .  #   .  G"));
    let definitions = json!({
        "learner in expect": client.at("textDocument/definition", 18, 7),
        "grid symbol": client.at("textDocument/definition", 2, 2),
    });
    assert_eq!(
        definitions["learner in expect"]["range"]["start"],
        json!({ "line": 12, "character": 8 })
    );
    assert_json_snapshot!("definition", definitions);
    let symbols = client.request(
        "textDocument/documentSymbol",
        json!({ "textDocument": { "uri": URI } }),
    );
    assert_json_snapshot!("symbols", symbols);
    let edits = client.request(
        "textDocument/formatting",
        json!({ "textDocument": { "uri": URI }, "options": { "tabSize": 2, "insertSpaces": true } }),
    );
    assert_json_snapshot!("formatting", edits);
    client.notify(
        "textDocument/didChange",
        json!({ "textDocument": { "uri": URI, "version": 2 }, "contentChanges": [{ "text": BAD }] }),
    );
    let fixes = client.request(
        "textDocument/codeAction",
        json!({
            "textDocument": { "uri": URI },
            "range": { "start": { "line": 6, "character": 5 }, "end": { "line": 6, "character": 5 } },
            "context": { "diagnostics": [] }
        }),
    );
    assert_eq!(fixes[0]["title"], "replace with `floor`");
    assert_json_snapshot!("code_action", fixes);
    client.stop();
}

#[test]
fn a_run_from_the_editor_shows_pass_and_fail_and_fills_a_snapshot() {
    let mut client = Client::start();
    let mut text = fixed();
    text.push_str("expect q policy snapshot { }\n");
    client.open(&text);
    let lenses = |client: &mut Client| -> Vec<Value> {
        let lenses = client.request(
            "textDocument/codeLens",
            json!({ "textDocument": { "uri": URI } }),
        );
        lenses
            .as_array()
            .unwrap()
            .iter()
            .map(|l| json!({ "line": l["range"]["start"]["line"], "title": l["command"]["title"] }))
            .collect()
    };
    let before = lenses(&mut client);
    assert_eq!(before.len(), 3);
    assert!(
        before
            .iter()
            .all(|l| l["title"] == "▶ run the expectations"),
        "{before:?}"
    );
    let ran = client.request(
        "workspace/executeCommand",
        json!({ "command": "rlscript.run", "arguments": [URI] }),
    );
    assert_eq!(ran, Value::Null);
    let after = lenses(&mut client);
    assert!(
        after[2]["title"].as_str().unwrap().starts_with("FAIL"),
        "{after:?}"
    );
    assert_json_snapshot!("code_lens_after_a_run", after);
    let fill = client.request(
        "textDocument/codeAction",
        json!({
            "textDocument": { "uri": URI },
            "range": { "start": { "line": 20, "character": 0 }, "end": { "line": 20, "character": 0 } },
            "context": { "diagnostics": [] }
        }),
    );
    assert_eq!(
        fill[0]["title"],
        "fill the snapshot with the learned policy"
    );
    assert_json_snapshot!("code_action_fill", fill[0]["edit"]);
    client.stop();
}

#[test]
fn each_snapshot_kind_is_filled_under_its_own_title() {
    let mut client = Client::start();
    let mut text = fixed();
    text.push_str("expect optimal values snapshot { }\nexpect q metrics snapshot { }\n");
    client.open(&text);
    let ran = client.request(
        "workspace/executeCommand",
        json!({ "command": "rlscript.run", "arguments": [URI] }),
    );
    assert_eq!(ran, Value::Null);
    let title_at = |client: &mut Client, line: usize| {
        let actions = client.request(
            "textDocument/codeAction",
            json!({
                "textDocument": { "uri": URI },
                "range": { "start": { "line": line, "character": 0 }, "end": { "line": line, "character": 0 } },
                "context": { "diagnostics": [] }
            }),
        );
        actions[0]["title"].clone()
    };
    assert_eq!(
        title_at(&mut client, 20),
        "fill the snapshot with the optimal values"
    );
    assert_eq!(
        title_at(&mut client, 21),
        "fill the snapshot with the learned metrics"
    );
    client.stop();
}
