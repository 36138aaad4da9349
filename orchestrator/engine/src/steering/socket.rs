//! The control socket: a Unix socket in the run's own folder (mode 0700,
//! so only its user reaches it; each peer's uid is checked too) through
//! which `swarm control TAG …` asks. One request a connection: a line of
//! words in, the answer as one line of JSON out.

use std::io::{BufRead, BufReader, Read, Write};
use std::os::unix::net::{UnixListener, UnixStream};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::thread::JoinHandle;
use std::time::Duration;

use crossbeam::channel::Sender;

use super::{Answer, Ask};

/// The socket's name in the run's folder.
pub const CONTROL_SOCKET: &str = "control.sock";

/// The longest a request waits for the run's answer (a paused world
/// answers at once; a busy tick of N = 1,000 takes tens of ms).
const ANSWER_WAIT: Duration = Duration::from_secs(30);

/// The longest request line read (bytes): the longest request is tens.
pub const MAX_REQUEST_BYTES: u64 = 4096;

/// Connections served at once, each on a thread of its own, so that a
/// client that says nothing delays no other; one more is refused at once.
const AT_ONCE: usize = 16;

/// Serving the socket until dropped.
pub struct ControlSocket {
    path: PathBuf,
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
}

impl ControlSocket {
    /// Binds `folder/control.sock` and serves it on a thread of its own.
    pub fn bind(folder: &Path, ask: Sender<Ask>) -> std::io::Result<Self> {
        let path = folder.join(CONTROL_SOCKET);
        let listener = UnixListener::bind(&path)?;
        let stop = Arc::new(AtomicBool::new(false));
        let stopped = stop.clone();
        let thread = std::thread::Builder::new()
            .name("control-socket".into())
            .spawn(move || serve(&listener, &ask, &stopped))?;
        Ok(Self {
            path,
            stop,
            thread: Some(thread),
        })
    }
}

impl Drop for ControlSocket {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        // The thread waits in accept: a connection of our own wakes it.
        let woken = UnixStream::connect(&self.path).is_ok();
        if let Some(thread) = self.thread.take()
            && woken
        {
            let _ = thread.join();
        }
    }
}

fn serve(listener: &UnixListener, ask: &Sender<Ask>, stop: &AtomicBool) {
    let serving = Arc::new(AtomicUsize::new(0));
    loop {
        let accepted = listener.accept();
        if stop.load(Ordering::Relaxed) {
            return;
        }
        let Ok((stream, _)) = accepted else {
            std::thread::sleep(Duration::from_millis(50));
            continue;
        };
        if serving.fetch_add(1, Ordering::AcqRel) >= AT_ONCE {
            serving.fetch_sub(1, Ordering::AcqRel);
            let busy = format!("{AT_ONCE} requests are being served: ask again");
            write_answer(&stream, &Answer::refused(busy));
            continue;
        }
        let (ask, done) = (ask.clone(), serving.clone());
        let spawned = std::thread::Builder::new()
            .name("control-request".into())
            .spawn(move || {
                answer_one(&stream, &ask);
                done.fetch_sub(1, Ordering::AcqRel);
            });
        if spawned.is_err() {
            serving.fetch_sub(1, Ordering::AcqRel);
        }
    }
}

/// Reads one request (a line of at most [`MAX_REQUEST_BYTES`]), asks the
/// run, writes its answer.
fn answer_one(stream: &UnixStream, ask: &Sender<Ask>) {
    let _ = stream.set_read_timeout(Some(Duration::from_secs(5)));
    let answer = match peer(stream) {
        Err(why) => Answer::refused(why),
        Ok(pid) => {
            let mut line = String::new();
            let read = BufReader::new(stream.take(MAX_REQUEST_BYTES)).read_line(&mut line);
            match read {
                Ok(_) if !line.ends_with('\n') && line.len() as u64 == MAX_REQUEST_BYTES => {
                    Answer::refused(format!(
                        "a request is a line of at most {MAX_REQUEST_BYTES} bytes"
                    ))
                }
                Ok(_) => ask_run(ask, line.trim(), format!("swarm control (pid {pid})")),
                Err(e) => Answer::refused(format!("could not read the request: {e}")),
            }
        }
    };
    write_answer(stream, &answer);
}

fn write_answer(stream: &UnixStream, answer: &Answer) {
    let mut text = serde_json::to_string(answer).expect("an answer serialises");
    text.push('\n');
    let _ = (&*stream).write_all(text.as_bytes());
}

/// The peer's pid, if it is this user (the folder already keeps others
/// out: this is the second lock).
fn peer(stream: &UnixStream) -> Result<i32, String> {
    let cred = rustix::net::sockopt::socket_peercred(stream)
        .map_err(|e| format!("cannot tell who is asking: {e}"))?;
    let me = rustix::process::geteuid();
    if cred.uid != me {
        return Err(format!("only uid {} may steer this run", me.as_raw()));
    }
    Ok(cred.pid.as_raw_nonzero().get())
}

/// Asks the run and waits for its answer.
pub fn ask_run(ask: &Sender<Ask>, command: &str, by: String) -> Answer {
    let (answer, answered) = crossbeam::channel::bounded(1);
    let sent = ask.send(Ask {
        command: command.to_string(),
        by,
        answer,
    });
    if sent.is_err() {
        return Answer::refused("the run has ended");
    }
    match answered.recv_timeout(ANSWER_WAIT) {
        Ok(answer) => answer,
        Err(crossbeam::channel::RecvTimeoutError::Timeout) => {
            Answer::refused("no answer from the run within 30 s")
        }
        Err(crossbeam::channel::RecvTimeoutError::Disconnected) => {
            Answer::refused("the run has ended")
        }
    }
}
