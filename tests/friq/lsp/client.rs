//! A small JSON-RPC client that drives a real `friq lsp` over its stdin and stdout, for the
//! tests (`tests/friq/lsp`) and the benchmark (`benches/lsp.rs`).

use std::collections::VecDeque;
use std::io::{BufRead, BufReader, Write};
use std::path::Path;
use std::process::{Child, ChildStdin, Command, ExitStatus, Stdio};
use std::sync::mpsc::{Receiver, RecvTimeoutError, channel};
use std::time::{Duration, Instant};

use serde_json::{Value, json};

/// How long any answer may take before the client gives up: the server must never hang.
pub const PATIENCE: Duration = Duration::from_secs(60);

/// A running `friq lsp` and what it sent that nobody asked for yet.
pub struct Client {
    child: Child,
    stdin: Option<ChildStdin>,
    incoming: Receiver<Value>,
    /// Notifications (and unmatched responses) in the order they came.
    pending: VecDeque<Value>,
    next_id: i64,
}

impl Client {
    /// Start `friq lsp` (its stderr goes to the test's).
    pub fn start(friq: &Path) -> Client {
        let mut child = Command::new(friq)
            .arg("lsp")
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .expect("friq lsp starts");
        let stdout = child.stdout.take().expect("a piped stdout");
        let (send, incoming) = channel();
        std::thread::spawn(move || {
            let mut out = BufReader::new(stdout);
            while let Some(body) = read_frame(&mut out) {
                let value = serde_json::from_slice(&body).expect("the server sends JSON");
                if send.send(value).is_err() {
                    return;
                }
            }
        });
        Client {
            stdin: child.stdin.take(),
            child,
            incoming,
            pending: VecDeque::new(),
            next_id: 1,
        }
    }

    /// Start and initialize.
    pub fn initialized(friq: &Path) -> Client {
        let mut client = Client::start(friq);
        let reply = client.request("initialize", json!({"capabilities": {}, "processId": null}));
        assert!(reply["result"]["capabilities"].is_object(), "{reply}");
        client.notify("initialized", json!({}));
        client
    }

    /// Send bytes as they are.
    pub fn send_raw(&mut self, bytes: &[u8]) {
        let stdin = self.stdin.as_mut().expect("stdin is open");
        stdin
            .write_all(bytes)
            .and_then(|()| stdin.flush())
            .expect("the server reads");
    }

    /// Send one framed message.
    pub fn send(&mut self, message: &Value) {
        let body = message.to_string();
        self.send_raw(format!("Content-Length: {}\r\n\r\n{body}", body.len()).as_bytes());
    }

    /// Send a request and wait for its response (the whole message: `result` or `error`).
    pub fn request(&mut self, method: &str, params: Value) -> Value {
        let id = self.next_id;
        self.next_id += 1;
        self.send(&json!({"jsonrpc": "2.0", "id": id, "method": method, "params": params}));
        self.response(&json!(id))
    }

    /// Wait for the response to the request `id`.
    pub fn response(&mut self, id: &Value) -> Value {
        if let Some(i) = self.pending.iter().position(|m| is_response(m, id)) {
            return self.pending.remove(i).expect("found");
        }
        loop {
            let message = self.receive();
            if is_response(&message, id) {
                return message;
            }
            self.pending.push_back(message);
        }
    }

    /// Send a notification.
    pub fn notify(&mut self, method: &str, params: Value) {
        self.send(&json!({"jsonrpc": "2.0", "method": method, "params": params}));
    }

    /// Wait for the next notification of `method` (earlier ones of other methods are kept).
    pub fn notification(&mut self, method: &str) -> Value {
        if let Some(i) = self.pending.iter().position(|m| m["method"] == method) {
            return self.pending.remove(i).expect("found");
        }
        loop {
            let message = self.receive();
            if message["method"] == method {
                return message;
            }
            self.pending.push_back(message);
        }
    }

    /// The next diagnostics published for `uri` (`params`: `uri`, `version`, `diagnostics`).
    pub fn diagnostics(&mut self, uri: &str) -> Value {
        loop {
            let n = self.notification("textDocument/publishDiagnostics");
            if n["params"]["uri"] == uri {
                return n["params"].clone();
            }
        }
    }

    /// Open a document.
    pub fn open(&mut self, uri: &str, text: &str) {
        self.notify(
            "textDocument/didOpen",
            json!({"textDocument": {"uri": uri, "languageId": "frb", "version": 1, "text": text}}),
        );
    }

    /// Replace a range of a document (LSP positions: line, UTF-16 column).
    pub fn change(
        &mut self,
        uri: &str,
        version: i32,
        from: (u32, u32),
        to: (u32, u32),
        text: &str,
    ) {
        let range = json!({
            "start": {"line": from.0, "character": from.1},
            "end": {"line": to.0, "character": to.1},
        });
        self.notify(
            "textDocument/didChange",
            json!({
                "textDocument": {"uri": uri, "version": version},
                "contentChanges": [{"range": range, "text": text}],
            }),
        );
    }

    /// `{"textDocument": {"uri": ..}, "position": ..}`.
    pub fn at(uri: &str, line: u32, character: u32) -> Value {
        json!({"textDocument": {"uri": uri}, "position": {"line": line, "character": character}})
    }

    /// `shutdown`, `exit`, and the exit status.
    pub fn shutdown(mut self) -> ExitStatus {
        let reply = self.request("shutdown", Value::Null);
        assert_eq!(reply["result"], Value::Null, "{reply}");
        self.notify("exit", Value::Null);
        self.wait()
    }

    /// Close stdin and wait for the server to end (at most [`PATIENCE`]).
    pub fn wait(mut self) -> ExitStatus {
        drop(self.stdin.take());
        let deadline = Instant::now() + PATIENCE;
        loop {
            if let Some(status) = self.child.try_wait().expect("the server can be waited for") {
                return status;
            }
            assert!(Instant::now() < deadline, "friq lsp did not exit");
            std::thread::sleep(Duration::from_millis(20));
        }
    }

    fn receive(&mut self) -> Value {
        match self.incoming.recv_timeout(PATIENCE) {
            Ok(m) => m,
            Err(RecvTimeoutError::Timeout) => panic!("friq lsp sent nothing for {PATIENCE:?}"),
            Err(RecvTimeoutError::Disconnected) => panic!("friq lsp closed its output"),
        }
    }
}

impl Drop for Client {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn is_response(message: &Value, id: &Value) -> bool {
    message.get("method").is_none() && message["id"] == *id
}

/// One framed message body; `None` at the end of the output.
fn read_frame(out: &mut impl BufRead) -> Option<Vec<u8>> {
    let mut length = None;
    loop {
        let mut line = String::new();
        if out.read_line(&mut line).ok()? == 0 {
            return None;
        }
        let line = line.trim_end();
        if line.is_empty() {
            break;
        }
        if let Some(n) = line.strip_prefix("Content-Length: ") {
            length = n.parse().ok();
        }
    }
    let mut body = vec![0; length.expect("the server sends a Content-Length")];
    out.read_exact(&mut body).ok()?;
    Some(body)
}
