//! The main loop: one thread takes messages off the connection's channel, one at a time, and
//! answers each request before it takes the next (no async runtime).
//!
//! Diagnostics are published when a document opens, and after edits once the client paused
//! for [`QUIET`], so that typing in a large file does not check it on every keystroke; a
//! request that needs the current text analysed (hover, definition, ...) analyses it at
//! once and publishes its diagnostics too. Completion reads the text as it is and the names
//! of the last text that parsed, so it never waits for a check.
//!
//! A request that fails answers with an error (`InvalidParams` for parameters that do not
//! fit, `RequestFailed` with a message for a refused rename, `InternalError` if a handler
//! panicked) and the loop goes on; unknown notifications are ignored, as the protocol says.

use std::collections::HashMap;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::time::{Duration, Instant};

use crossbeam_channel::{RecvTimeoutError, Sender};
use lsp_server::{Connection, ErrorCode, Message, Notification, Request, Response};
use lsp_types::notification::{
    DidChangeTextDocument, DidCloseTextDocument, DidOpenTextDocument, Notification as _,
    PublishDiagnostics,
};
use lsp_types::request::{
    CodeActionRequest, Completion, DocumentSymbolRequest, Formatting, GotoDefinition, HoverRequest,
    PrepareRenameRequest, References, Rename, Request as _,
};
use lsp_types::{
    CodeActionParams, CompletionParams, DocumentFormattingParams, DocumentSymbolParams,
    GotoDefinitionParams, HoverParams, PublishDiagnosticsParams, ReferenceParams, RenameParams,
    TextDocumentPositionParams, Uri,
};
use serde::Serialize;
use serde::de::DeserializeOwned;
use serde_json::Value;

use super::document::Document;
use super::{capabilities, requests};

/// How long the client must pause typing before a changed document is checked.
pub const QUIET: Duration = Duration::from_millis(150);

/// Where the session is (LSP 3.17 "Lifecycle Messages").
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Phase {
    /// Before `initialize`: every request but it is refused, notifications but `exit` dropped.
    Waiting,
    Running,
    /// After `shutdown`: requests are refused, `exit` ends with code 0.
    ShutDown,
}

/// A failed request: the error code and message of its response.
#[derive(Debug)]
pub struct Failure {
    pub code: ErrorCode,
    pub message: String,
}

impl Failure {
    pub fn new(code: ErrorCode, message: impl Into<String>) -> Failure {
        Failure {
            code,
            message: message.into(),
        }
    }
}

/// The server's state.
pub struct Server {
    sender: Sender<Message>,
    phase: Phase,
    documents: HashMap<Uri, Document>,
    /// Documents edited since their diagnostics were published, with their last edit.
    edited: HashMap<Uri, Instant>,
}

/// Serve a connection until `exit` or the end of the input; the process's exit code: 0 after
/// `shutdown`, 1 otherwise (as LSP says).
pub fn serve(connection: &Connection) -> i32 {
    let mut server = Server {
        sender: connection.sender.clone(),
        phase: Phase::Waiting,
        documents: HashMap::new(),
        edited: HashMap::new(),
    };
    loop {
        let next = match server.next_check() {
            Some(due) => connection.receiver.recv_deadline(due),
            None => connection
                .receiver
                .recv()
                .map_err(|_| RecvTimeoutError::Disconnected),
        };
        match next {
            Ok(message) => {
                if let Some(code) = server.handle(message) {
                    return code;
                }
            }
            Err(RecvTimeoutError::Timeout) => server.publish_quiet(),
            Err(RecvTimeoutError::Disconnected) => return server.exit_code(),
        }
    }
}

impl Server {
    fn exit_code(&self) -> i32 {
        if self.phase == Phase::ShutDown { 0 } else { 1 }
    }

    /// Handle one message; `Some(code)` when the server is to exit.
    fn handle(&mut self, message: Message) -> Option<i32> {
        match message {
            Message::Request(r) => self.request(r),
            Message::Notification(n) if n.method == "exit" => return Some(self.exit_code()),
            Message::Notification(n) if self.phase == Phase::Running => {
                let method = n.method.clone();
                if catch_unwind(AssertUnwindSafe(|| self.notification(n))).is_err() {
                    super::log(&format!("the notification `{method}` failed"));
                }
            }
            // Before `initialize` and after `shutdown` notifications are dropped; this
            // server sends no requests, so a response answers none.
            Message::Notification(_) | Message::Response(_) => {}
        }
        None
    }

    fn request(&mut self, r: Request) {
        let id = r.id.clone();
        let method = r.method.clone();
        let reply = match (self.phase, method.as_str()) {
            (Phase::Waiting, "initialize") => {
                self.phase = Phase::Running;
                Ok(capabilities::initialize_result())
            }
            (Phase::Waiting, _) => Err(Failure::new(
                ErrorCode::ServerNotInitialized,
                "the server is not initialized: send `initialize` first",
            )),
            (Phase::ShutDown, _) => Err(Failure::new(
                ErrorCode::InvalidRequest,
                "the server is shut down: only `exit` is left",
            )),
            (Phase::Running, "initialize") => Err(Failure::new(
                ErrorCode::InvalidRequest,
                "the server is already initialized",
            )),
            (Phase::Running, "shutdown") => {
                self.phase = Phase::ShutDown;
                Ok(Value::Null)
            }
            (Phase::Running, _) => catch_unwind(AssertUnwindSafe(|| self.dispatch(r)))
                .unwrap_or_else(|_| {
                    Err(Failure::new(
                        ErrorCode::InternalError,
                        format!("friq lsp failed on `{method}`; the server goes on"),
                    ))
                }),
        };
        let response = match reply {
            // Not `new_ok`, which would encode the encoded value again (a deep copy).
            Ok(value) => Response {
                id,
                response_result: Ok(value),
            },
            Err(f) => Response::new_err(id, f.code as i32, f.message),
        };
        self.send(response.into());
    }

    fn dispatch(&mut self, r: Request) -> Result<Value, Failure> {
        let params = r.params;
        match r.method.as_str() {
            HoverRequest::METHOD => self.on(params, |d, _, p: HoverParams| requests::hover(d, p)),
            Completion::METHOD => self.on(params, |d, _, p: CompletionParams| {
                requests::completion(d, p)
            }),
            Formatting::METHOD => self.on(params, |d, _, _: DocumentFormattingParams| {
                requests::formatting(d)
            }),
            GotoDefinition::METHOD => self.on(params, |d, u, p: GotoDefinitionParams| {
                requests::definition(d, u, p)
            }),
            References::METHOD => self.on(params, |d, u, p: ReferenceParams| {
                requests::references(d, u, p)
            }),
            PrepareRenameRequest::METHOD => self
                .on(params, |d, _, p: TextDocumentPositionParams| {
                    requests::prepare_rename(d, p)
                }),
            Rename::METHOD => self.on(params, |d, u, p: RenameParams| requests::rename(d, u, p)),
            DocumentSymbolRequest::METHOD => {
                self.on(params, |d, _, _: DocumentSymbolParams| requests::symbols(d))
            }
            CodeActionRequest::METHOD => self.on(params, |d, u, p: CodeActionParams| {
                requests::code_actions(d, u, p)
            }),
            other => Err(Failure::new(
                ErrorCode::MethodNotFound,
                format!("friq lsp has no method `{other}`"),
            )),
        }
    }

    /// Run a request on the document it names; a text it analysed gets its diagnostics
    /// published.
    fn on<P: DeserializeOwned + Addressed, R: Serialize>(
        &mut self,
        params: Value,
        handler: impl FnOnce(&mut Document, &Uri, P) -> Result<R, Failure>,
    ) -> Result<Value, Failure> {
        let params: P = serde_json::from_value(params).map_err(|e| {
            Failure::new(ErrorCode::InvalidParams, format!("invalid parameters: {e}"))
        })?;
        let uri = params.uri().clone();
        let doc = self.documents.get_mut(&uri).ok_or_else(|| {
            Failure::new(
                ErrorCode::InvalidParams,
                format!("the document `{}` is not open", uri.as_str()),
            )
        })?;
        let was_analysed = doc.is_analysed();
        let result = handler(doc, &uri, params)?;
        if !was_analysed && doc.is_analysed() {
            self.publish(&uri);
        }
        serde_json::to_value(result).map_err(|e| {
            Failure::new(
                ErrorCode::InternalError,
                format!("cannot encode the result: {e}"),
            )
        })
    }

    fn notification(&mut self, n: Notification) {
        let params = n.params;
        match n.method.as_str() {
            DidOpenTextDocument::METHOD => {
                if let Some(p) = parse::<lsp_types::DidOpenTextDocumentParams>(params) {
                    let d = p.text_document;
                    let name = display_name(&d.uri);
                    self.documents
                        .insert(d.uri.clone(), Document::new(name, d.text, d.version));
                    self.publish(&d.uri);
                }
            }
            DidChangeTextDocument::METHOD => {
                if let Some(p) = parse::<lsp_types::DidChangeTextDocumentParams>(params) {
                    let uri = p.text_document.uri;
                    if let Some(doc) = self.documents.get_mut(&uri) {
                        doc.edit(p.text_document.version, p.content_changes);
                        self.edited.insert(uri, Instant::now());
                    }
                }
            }
            DidCloseTextDocument::METHOD => {
                if let Some(p) = parse::<lsp_types::DidCloseTextDocumentParams>(params) {
                    let uri = p.text_document.uri;
                    self.documents.remove(&uri);
                    self.edited.remove(&uri);
                    self.send_diagnostics(uri, Vec::new(), None);
                }
            }
            _ => {} // `initialized`, `didSave`, `$/cancelRequest`, ...: nothing to do
        }
    }

    /// When the next edited document is due to be checked.
    fn next_check(&self) -> Option<Instant> {
        self.edited.values().min().map(|&t| t + QUIET)
    }

    /// Check and publish every edited document whose client paused for [`QUIET`].
    fn publish_quiet(&mut self) {
        let now = Instant::now();
        let due: Vec<Uri> = self
            .edited
            .iter()
            .filter(|(_, t)| **t + QUIET <= now)
            .map(|(u, _)| u.clone())
            .collect();
        for uri in due {
            self.publish(&uri);
        }
    }

    /// Analyse a document if it changed, and publish its diagnostics.
    fn publish(&mut self, uri: &Uri) {
        self.edited.remove(uri);
        let Some(doc) = self.documents.get_mut(uri) else {
            return;
        };
        let doc = doc.analysed();
        let diagnostics = super::diagnostics::diagnostics(doc, uri);
        let version = Some(doc.version());
        self.send_diagnostics(uri.clone(), diagnostics, version);
    }

    fn send_diagnostics(
        &self,
        uri: Uri,
        diagnostics: Vec<lsp_types::Diagnostic>,
        version: Option<i32>,
    ) {
        let params = PublishDiagnosticsParams {
            uri,
            diagnostics,
            version,
        };
        self.send(Notification::new(PublishDiagnostics::METHOD.into(), params).into());
    }

    fn send(&self, message: Message) {
        // The writer is gone only when stdout closed; the loop ends with the input then.
        let _ = self.sender.send(message);
    }
}

/// Parameters that name a document.
pub trait Addressed {
    fn uri(&self) -> &Uri;
}

macro_rules! addressed {
    ($($params:ty => $($field:ident).+;)*) => {
        $(impl Addressed for $params {
            fn uri(&self) -> &Uri {
                &self.$($field).+.uri
            }
        })*
    };
}

addressed! {
    HoverParams => text_document_position_params.text_document;
    CompletionParams => text_document_position.text_document;
    DocumentFormattingParams => text_document;
    GotoDefinitionParams => text_document_position_params.text_document;
    ReferenceParams => text_document_position.text_document;
    TextDocumentPositionParams => text_document;
    RenameParams => text_document_position.text_document;
    DocumentSymbolParams => text_document;
    CodeActionParams => text_document;
}

/// A notification's parameters, or a line on stderr when they do not fit.
fn parse<P: DeserializeOwned>(params: Value) -> Option<P> {
    serde_json::from_value(params)
        .map_err(|e| {
            super::log(&format!(
                "ignored a notification with invalid parameters: {e}"
            ))
        })
        .ok()
}

/// The name the library knows a document by: its path for `file:` URIs, else the URI.
fn display_name(uri: &Uri) -> String {
    match uri.scheme().map(|s| s.as_str()) {
        Some("file") => uri.path().as_str().to_string(),
        _ => uri.as_str().to_string(),
    }
}
