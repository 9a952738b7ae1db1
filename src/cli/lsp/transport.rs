//! The stdio transport: LSP's framed JSON-RPC messages between stdin/stdout and a channel
//! pair, an [`lsp_server::Connection`].
//!
//! lsp-server's own stdio transport stops reading at the first malformed message and
//! allocates whatever a `Content-Length` asks for; a language server must outlive a client
//! that sends garbage. This one skips a frame it cannot read (a header line without
//! `Content-Length`, a body over [`MAX_BODY`], text that is not JSON) with a line on stderr,
//! answers a request that is JSON but no valid message with `InvalidRequest` when it has an
//! id to answer, and finds the next `Content-Length` header even when garbage precedes it on
//! its line. It ends at the end of stdin, or after `exit`.

use std::io::{self, BufRead, Read};

use super::log;
use std::thread::JoinHandle;

use crossbeam_channel::{Receiver, Sender, bounded, unbounded};
use lsp_server::{Connection, ErrorCode, Message, RequestId, Response};

/// The largest message body read; a larger one is skipped unread. A 20,000-rule file is
/// about 2 MB, JSON-escaped a little more.
pub const MAX_BODY: usize = 256 << 20;

/// The longest header line kept; the rest of a longer one is skipped.
const MAX_HEADER_LINE: u64 = 4096;

/// The reader and writer threads.
pub struct IoThreads {
    writer: JoinHandle<io::Result<()>>,
}

impl IoThreads {
    /// Wait for the writer to send every message the server sent; the reader is left to the
    /// end of stdin.
    pub fn join(self) -> io::Result<()> {
        self.writer
            .join()
            .unwrap_or_else(|_| Err(io::Error::other("the writer thread panicked")))
    }
}

/// A connection over stdin and stdout.
pub fn stdio() -> (Connection, IoThreads) {
    let (sender, from_server) = unbounded::<Message>();
    let (to_server, receiver) = bounded::<Message>(0);
    let (replies, from_reader) = unbounded::<Message>();
    let writer = std::thread::spawn(move || write_messages(&from_server, &from_reader));
    std::thread::spawn(move || {
        read_messages(&mut io::stdin().lock(), &to_server, &replies, MAX_BODY);
    });
    (Connection { sender, receiver }, IoThreads { writer })
}

/// Write the server's messages and the reader's answers to stdout until the server is done.
fn write_messages(server: &Receiver<Message>, reader: &Receiver<Message>) -> io::Result<()> {
    let mut out = io::stdout().lock();
    loop {
        crossbeam_channel::select! {
            recv(server) -> m => match m {
                Ok(m) => m.write(&mut out)?,
                Err(_) => return Ok(()),
            },
            recv(reader) -> m => match m {
                Ok(m) => m.write(&mut out)?,
                // The reader is done: only the server's messages are left.
                Err(_) => return server.iter().try_for_each(|m| m.write(&mut out)),
            },
        }
    }
}

/// Read messages until the end of the input or `exit`, sending them to the server and the
/// answers to invalid requests to the writer.
pub fn read_messages(
    input: &mut impl BufRead,
    server: &Sender<Message>,
    writer: &Sender<Message>,
    max_body: usize,
) {
    loop {
        let body = match read_frame(input, max_body) {
            Ok(Some(Frame::Body(body))) => body,
            Ok(Some(Frame::Skipped(why))) => {
                log(&why);
                continue;
            }
            Ok(None) => return,
            Err(e) => return log(&format!("cannot read the input: {e}")),
        };
        match decode(&body) {
            Decoded::Message(m) => {
                let exit = matches!(&m, Message::Notification(n) if n.method == "exit");
                if server.send(m).is_err() || exit {
                    return;
                }
            }
            Decoded::Invalid(reply) => {
                let _ = writer.send(reply.into());
            }
            Decoded::Skipped(why) => log(&why),
        }
    }
}

/// One framed message.
#[derive(Debug, PartialEq)]
enum Frame {
    /// The body of a message.
    Body(Vec<u8>),
    /// A frame that could not be read, and why.
    Skipped(String),
}

/// Read one frame: header lines up to an empty line, then `Content-Length` bytes (at most
/// `max_body`). `None` at the end of the input.
fn read_frame(input: &mut impl BufRead, max_body: usize) -> io::Result<Option<Frame>> {
    let mut length = None;
    let mut any = false;
    loop {
        let mut line = Vec::new();
        input.take(MAX_HEADER_LINE).read_until(b'\n', &mut line)?;
        if line.is_empty() {
            return Ok(None);
        }
        if !line.ends_with(b"\n") {
            skip_line(input)?;
        }
        let text = String::from_utf8_lossy(&line);
        if text.trim().is_empty() {
            if any {
                break;
            }
            continue; // blank lines between frames
        }
        any = true;
        if let Some(n) = content_length(&text) {
            length = Some(n);
        }
    }
    let Some(length) = length else {
        return Ok(Some(Frame::Skipped(
            "ignored a message without a `Content-Length` header".into(),
        )));
    };
    let Ok(length) = length else {
        return Ok(Some(Frame::Skipped(
            "ignored a message whose `Content-Length` is no number".into(),
        )));
    };
    if length > max_body {
        io::copy(&mut input.take(length as u64), &mut io::sink())?;
        return Ok(Some(Frame::Skipped(format!(
            "ignored a message of {length} bytes (at most {max_body} are read)"
        ))));
    }
    let mut body = vec![0; length];
    input.read_exact(&mut body)?;
    Ok(Some(Frame::Body(body)))
}

/// The rest of an over-long line.
fn skip_line(input: &mut impl BufRead) -> io::Result<()> {
    let mut rest = Vec::new();
    loop {
        rest.clear();
        let n = input.take(MAX_HEADER_LINE).read_until(b'\n', &mut rest)?;
        if n == 0 || rest.ends_with(b"\n") {
            return Ok(());
        }
    }
}

/// The value of a `Content-Length:` header anywhere in a line (case-insensitive).
fn content_length(line: &str) -> Option<Result<usize, ()>> {
    let at = line.to_ascii_lowercase().find("content-length:")?;
    let value = line[at + "content-length:".len()..].trim();
    Some(value.parse().map_err(|_| ()))
}

/// What a message body holds.
enum Decoded {
    Message(Message),
    /// An invalid request, with the error response to it.
    Invalid(Response),
    /// Something no one can be answered for, and why.
    Skipped(String),
}

fn decode(body: &[u8]) -> Decoded {
    let message = serde_json::from_slice::<Message>(body);
    // Only the id is read again, skipping the rest (a didOpen holds the whole document).
    let id = || {
        let object = body.trim_ascii_start().first() == Some(&b'{');
        let id = serde_json::from_slice::<Id>(body).map(|i| i.id.filter(|v| !v.is_null()));
        id.map(|id| id.filter(|_| object))
    };
    match message {
        // A request whose id lsp-server cannot hold (say 1.5) reads as a notification.
        Ok(Message::Notification(n)) => match id() {
            Ok(Some(id)) => Decoded::Skipped(format!(
                "ignored a request with the id {id}: an id is a string or a 32-bit integer"
            )),
            _ => Decoded::Message(Message::Notification(n)),
        },
        Ok(m) => Decoded::Message(m),
        Err(e) => match id() {
            Err(e) => Decoded::Skipped(format!("ignored a message that is not JSON: {e}")),
            Ok(Some(id)) => match serde_json::from_value::<RequestId>(id) {
                Ok(id) => Decoded::Invalid(Response::new_err(
                    id,
                    ErrorCode::InvalidRequest as i32,
                    format!("not a JSON-RPC request, response or notification: {e}"),
                )),
                Err(_) => Decoded::Skipped(format!("ignored an invalid message: {e}")),
            },
            Ok(None) => Decoded::Skipped(format!("ignored an invalid message: {e}")),
        },
    }
}

/// A message's id, whatever else it holds.
#[derive(serde::Deserialize)]
struct Id {
    id: Option<serde_json::Value>,
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frames(input: &[u8]) -> Vec<Frame> {
        let mut input = input;
        std::iter::from_fn(|| read_frame(&mut input, 16).unwrap()).collect()
    }

    #[test]
    fn frames_survive_garbage() {
        let input = b"Content-Length: 2\r\n\r\n{}garbage Content-Length: 3\r\n\r\n[1]\
            X-Other: y\r\n\r\nContent-Length: 99999999999999999999\r\n\r\n\
            Content-Length: 1\r\ncontent-type: x\r\n\r\n1";
        assert_eq!(
            frames(input),
            [
                Frame::Body(b"{}".to_vec()),
                Frame::Body(b"[1]".to_vec()),
                Frame::Skipped("ignored a message without a `Content-Length` header".into()),
                Frame::Skipped("ignored a message whose `Content-Length` is no number".into()),
                Frame::Body(b"1".to_vec()),
            ]
        );
    }

    #[test]
    fn oversized_bodies_are_skipped_unread() {
        let mut input = b"Content-Length: 17\r\n\r\n".to_vec();
        input.extend([b' '; 17]);
        input.extend(b"Content-Length: 2\r\n\r\n{}");
        let got = frames(&input);
        assert!(matches!(&got[0], Frame::Skipped(s) if s.contains("at most")));
        assert_eq!(got[1], Frame::Body(b"{}".to_vec()));
    }

    #[test]
    fn invalid_requests_are_answered_when_they_have_an_id() {
        let reply = |body: &str| match decode(body.as_bytes()) {
            Decoded::Invalid(r) => Some(serde_json::to_value(r).unwrap()),
            Decoded::Message(_) | Decoded::Skipped(_) => None,
        };
        let r = reply(r#"{"jsonrpc":"2.0","id":7,"method":3}"#).expect("an answer");
        assert_eq!(r["id"], 7);
        assert_eq!(r["error"]["code"], ErrorCode::InvalidRequest as i32);
        assert!(reply(r#"{"jsonrpc":"2.0","method":3}"#).is_none());
        assert!(reply("{not json").is_none());
        assert!(reply("[7, 8]").is_none(), "an array has no id to answer");
        assert!(matches!(
            decode(br#"{"jsonrpc":"2.0","id":1.5,"method":"hover"}"#),
            Decoded::Skipped(_)
        ));
        assert!(matches!(
            decode(br#"{"jsonrpc":"2.0","id":1,"method":"shutdown"}"#),
            Decoded::Message(Message::Request(_))
        ));
    }
}
