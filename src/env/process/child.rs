//! The operating-system side of a process environment: starting the child with piped
//! standard streams, a reader thread per output stream, and reaping.
//!
//! Waiting for a reply never busy-waits. On Unix the reading thread itself waits for the
//! child's standard output with `poll(2)` and the time left before the deadline, then reads:
//! one wake-up per reply. Elsewhere a thread reads standard output line by line into a
//! bounded channel and the wait is a `recv_timeout`, which costs a second wake-up per reply
//! (about 2 µs of friq's time per step, measured with `friq bench process`). Either way a
//! runaway writer is held back by the line cap. Standard error is drained continuously (a
//! full pipe would block the child) into the last few lines, kept for messages.

use std::collections::VecDeque;
use std::io::{BufReader, Read};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, ExitStatus, Stdio};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError, SyncSender};
use std::sync::{Arc, Mutex};
use std::thread;
use std::time::{Duration, Instant};

use super::error::StartFailure;
use super::wire::{self, Line};

/// How many lines of standard error a message shows.
const STDERR_LINES: usize = 10;

/// The longest standard-error line kept, in bytes; the rest of the line is dropped.
const STDERR_LINE: usize = 500;

/// A started child with its streams.
#[derive(Debug)]
pub struct Running {
    pub(super) child: Child,
    pub(super) stdin: Option<ChildStdin>,
    replies: Replies,
    stderr: Arc<Mutex<VecDeque<String>>>,
    stderr_done: Receiver<()>,
}

/// What waiting for a reply gave.
pub enum Waited {
    /// A line (or the end of the output).
    Line(Line),
    /// Nothing within the timeout.
    TimedOut,
}

impl Running {
    /// Starts `argv` in `dir`; a relative program path with a `/` starts at `dir`.
    pub fn spawn(argv: &[String], dir: &Path) -> Result<Running, StartFailure> {
        if !dir.is_dir() {
            return Err(StartFailure::NoDirectory(dir.display().to_string()));
        }
        let program = PathBuf::from(&argv[0]);
        let program = if argv[0].contains('/') && program.is_relative() {
            dir.join(program)
        } else {
            program
        };
        let mut command = Command::new(&program);
        command
            .args(&argv[1..])
            .current_dir(dir)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped());
        // A process group of its own: a terminal's Ctrl-C reaches friq alone, which finishes
        // the episode and then closes the environment (README "Environment protocol").
        #[cfg(unix)]
        std::os::unix::process::CommandExt::process_group(&mut command, 0);
        let mut child = command.spawn().map_err(|e| match e.kind() {
            std::io::ErrorKind::NotFound => StartFailure::NotFound,
            std::io::ErrorKind::PermissionDenied => StartFailure::NotExecutable(argv[0].clone()),
            _ => StartFailure::Other(e.to_string()),
        })?;
        let stdout = child.stdout.take().expect("stdout is piped");
        let stderr = child.stderr.take().expect("stderr is piped");
        let tail = Arc::new(Mutex::new(VecDeque::new()));
        let (done_tx, stderr_done) = mpsc::sync_channel(0);
        let started = Replies::new(stdout).and_then(|replies| {
            let tail = Arc::clone(&tail);
            spawn_thread("friq-env-stderr", move || {
                keep_tail(stderr, &tail);
                drop(done_tx);
            })
            .map(|()| replies)
        });
        let replies = match started {
            Ok(r) => r,
            Err(e) => {
                let _ = child.kill();
                let _ = child.wait();
                return Err(StartFailure::Other(format!(
                    "cannot start a reader thread: {e}"
                )));
            }
        };
        Ok(Running {
            stdin: child.stdin.take(),
            child,
            replies,
            stderr: tail,
            stderr_done,
        })
    }

    /// The next line of standard output, waiting at most `timeout`.
    pub fn next_line(&mut self, timeout: Duration) -> Waited {
        self.replies.next(timeout)
    }

    /// How the child ended, waiting up to `grace` for it (then killing it), with the last
    /// lines of its standard error.
    pub fn ended(&mut self, grace: Duration) -> (String, Vec<String>) {
        let status = match self.wait(grace) {
            Some(s) => describe(s),
            None => {
                self.kill();
                "closed its output but kept running (friq stopped it)".to_owned()
            }
        };
        // Standard error closes when the child exits; wait briefly for its last lines.
        let _ = self.stderr_done.recv_timeout(Duration::from_millis(200));
        let lines = self.stderr.lock().map(|t| t.iter().cloned().collect());
        (status, lines.unwrap_or_default())
    }

    /// Waits up to `grace` for the child to exit. Sleeps between checks: this runs only when
    /// a session ends or fails, never per step.
    pub fn wait(&mut self, grace: Duration) -> Option<ExitStatus> {
        let start = Instant::now();
        let mut pause = Duration::from_millis(1);
        loop {
            match self.child.try_wait() {
                Ok(Some(status)) => return Some(status),
                Ok(None) if start.elapsed() < grace => {
                    thread::sleep(pause);
                    pause = (pause * 2).min(Duration::from_millis(20));
                }
                _ => return None,
            }
        }
    }

    /// Kills and reaps the child (it may have exited already).
    pub fn kill(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// `exited (exit status: 1)`, `was killed (signal: 9 (SIGKILL))`.
fn describe(status: ExitStatus) -> String {
    if status.code().is_some() {
        format!("exited ({status})")
    } else {
        format!("was killed ({status})")
    }
}

fn spawn_thread(name: &str, f: impl FnOnce() + Send + 'static) -> std::io::Result<()> {
    thread::Builder::new()
        .name(name.to_owned())
        .spawn(f)
        .map(drop)
}

/// Where the lines of the child's standard output come from.
#[derive(Debug)]
enum Replies {
    /// Read here, after `poll(2)` says there is something (Unix).
    #[cfg(unix)]
    Polled {
        reader: BufReader<Polled>,
        buf: Vec<u8>,
    },
    /// Read by a thread into a channel (any platform).
    #[cfg_attr(unix, allow(dead_code))]
    Threaded(Receiver<Line>),
}

impl Replies {
    #[cfg(unix)]
    fn new(stdout: std::process::ChildStdout) -> std::io::Result<Replies> {
        let polled = Polled {
            stdout,
            deadline: Instant::now(),
        };
        Ok(Replies::Polled {
            reader: BufReader::new(polled),
            buf: Vec::new(),
        })
    }

    #[cfg(not(unix))]
    fn new(stdout: std::process::ChildStdout) -> std::io::Result<Replies> {
        Replies::threaded(stdout)
    }

    /// A thread sends each line of `stdout` into a bounded channel.
    #[cfg_attr(unix, allow(dead_code))]
    fn threaded(stdout: impl Read + Send + 'static) -> std::io::Result<Replies> {
        let (tx, rx) = mpsc::sync_channel(2);
        spawn_thread("friq-env-stdout", move || read_replies(stdout, &tx))?;
        Ok(Replies::Threaded(rx))
    }

    fn next(&mut self, timeout: Duration) -> Waited {
        match self {
            #[cfg(unix)]
            Replies::Polled { reader, buf } => {
                reader.get_mut().deadline = Instant::now() + timeout;
                match wire::read_line(reader, buf, wire::MAX_LINE) {
                    Ok(line) => Waited::Line(line),
                    Err(e) if e.kind() == std::io::ErrorKind::TimedOut => Waited::TimedOut,
                    Err(_) => Waited::Line(Line::Eof),
                }
            }
            Replies::Threaded(rx) => match rx.recv_timeout(timeout) {
                Ok(line) => Waited::Line(line),
                Err(RecvTimeoutError::Timeout) => Waited::TimedOut,
                // The reader thread ended after sending its last event.
                Err(RecvTimeoutError::Disconnected) => Waited::Line(Line::Eof),
            },
        }
    }
}

/// The child's standard output, read only once `poll(2)` reports it readable before the
/// deadline; past it a read fails with [`std::io::ErrorKind::TimedOut`].
#[cfg(unix)]
#[derive(Debug)]
struct Polled {
    stdout: std::process::ChildStdout,
    deadline: Instant,
}

#[cfg(unix)]
impl Read for Polled {
    fn read(&mut self, out: &mut [u8]) -> std::io::Result<usize> {
        use rustix::event::{PollFd, PollFlags, Timespec, poll};
        loop {
            let left = self.deadline.saturating_duration_since(Instant::now());
            let left = Timespec::try_from(left).unwrap_or(Timespec {
                tv_sec: i64::from(i32::MAX),
                tv_nsec: 0,
            });
            let mut fds = [PollFd::new(&self.stdout, PollFlags::IN)];
            match poll(&mut fds, Some(&left)) {
                Ok(0) => return Err(std::io::ErrorKind::TimedOut.into()),
                // Readable, or hung up / failed: the read gives the data, the end or the error.
                Ok(_) => return self.stdout.read(out),
                Err(rustix::io::Errno::INTR) => {}
                Err(e) => return Err(e.into()),
            }
        }
    }
}

/// Sends each line of `stdout` until the end, a line over the cap or a closed receiver.
fn read_replies(stdout: impl Read, tx: &SyncSender<Line>) {
    let mut reader = BufReader::new(stdout);
    let mut buf = Vec::new();
    loop {
        let line = wire::read_line(&mut reader, &mut buf, wire::MAX_LINE).unwrap_or(Line::Eof);
        let last = matches!(line, Line::Eof | Line::TooLong(_));
        if tx.send(line).is_err() || last {
            return;
        }
    }
}

/// Keeps the last [`STDERR_LINES`] lines of `stderr` in `tail`.
fn keep_tail(stderr: impl Read, tail: &Mutex<VecDeque<String>>) {
    let mut reader = BufReader::new(stderr);
    let mut buf = Vec::new();
    loop {
        let text = match wire::read_line(&mut reader, &mut buf, STDERR_LINE) {
            Ok(Line::Text(t) | Line::NotUtf8(t)) => t,
            Ok(Line::TooLong(t)) => {
                if wire::skip_line(&mut reader).is_err() {
                    return;
                }
                format!("{t}…")
            }
            Ok(Line::Eof) | Err(_) => return,
        };
        let Ok(mut tail) = tail.lock() else { return };
        if tail.len() == STDERR_LINES {
            tail.pop_front();
        }
        tail.push_back(text);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Both ways of reading give the line, then time out, then see the end.
    #[cfg(unix)]
    #[test]
    fn replies_time_out_and_end_either_way() {
        for threaded in [false, true] {
            let mut child = Command::new("sh")
                .args(["-c", "echo one; read x; printf 'partial'"])
                .stdin(Stdio::piped())
                .stdout(Stdio::piped())
                .spawn()
                .unwrap();
            let stdout = child.stdout.take().unwrap();
            let mut replies = if threaded {
                Replies::threaded(stdout).unwrap()
            } else {
                Replies::new(stdout).unwrap()
            };
            let line = |w: Waited| match w {
                Waited::Line(l) => l,
                Waited::TimedOut => panic!("timed out (threaded: {threaded})"),
            };
            assert_eq!(
                line(replies.next(Duration::from_secs(10))),
                Line::Text("one".into())
            );
            assert!(matches!(
                replies.next(Duration::from_millis(20)),
                Waited::TimedOut
            ));
            drop(child.stdin.take());
            let last = line(replies.next(Duration::from_secs(10)));
            assert_eq!(last, Line::Text("partial".into()));
            assert_eq!(line(replies.next(Duration::from_secs(10))), Line::Eof);
            child.wait().unwrap();
        }
    }

    #[test]
    fn the_tail_keeps_the_last_lines_cut() {
        let mut text = String::new();
        for i in 0..15 {
            text.push_str(&format!("line {i}\n"));
        }
        text.push_str(&"x".repeat(600));
        text.push('\n');
        let tail = Mutex::new(VecDeque::new());
        keep_tail(text.as_bytes(), &tail);
        let tail = tail.into_inner().unwrap();
        assert_eq!(tail.len(), STDERR_LINES);
        assert_eq!(tail[0], "line 6");
        assert_eq!(tail[9], format!("{}…", "x".repeat(STDERR_LINE)));
    }
}
