//! The lock of a sweep point: a file created whole and atomically (a staged copy hard-linked
//! into place, which fails as O_EXCL does when a lock exists) holding the holder's pid,
//! hostname, start time and attempt name, its modification time refreshed by a
//! heartbeat while the point runs. A lock whose holder is dead is taken over: on the same
//! host when the process is gone (`/proc/PID`), on any host when the heartbeat is older than
//! `STALE_AFTER`. The lock only saves duplicate work: that two runs of a point leave one
//! valid result rests on the atomic rename that places a result (`point.rs`).

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::thread::JoinHandle;
use std::time::{Duration, SystemTime, UNIX_EPOCH};

/// How often a running point refreshes its lock's modification time.
pub const HEARTBEAT_INTERVAL: Duration = Duration::from_secs(30);

/// A lock whose modification time is older than this is stale, whoever holds it (ten
/// heartbeats: a busy file server or a clock skew of a few minutes between hosts does not
/// make a live point look dead).
pub const STALE_AFTER: Duration = Duration::from_secs(300);

/// Who holds a lock, as written in it.
#[derive(Debug, Clone, PartialEq)]
pub struct Holder {
    /// Process id.
    pub pid: u32,
    /// Hostname (`/proc/sys/kernel/hostname`).
    pub host: String,
    /// Start of the attempt, seconds since the Unix epoch.
    pub started: u64,
    /// The attempt's unique name (host, pid, time, counter), also its work folder's suffix.
    pub attempt: String,
}

impl Holder {
    /// This process, for a new attempt.
    pub fn me() -> Holder {
        static COUNTER: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
        let n = COUNTER.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let now = SystemTime::now().duration_since(UNIX_EPOCH).unwrap_or_default();
        let host = hostname();
        let safe: String =
            host.chars().map(|c| if c.is_ascii_alphanumeric() || c == '-' { c } else { '_' }).collect();
        Holder {
            pid: std::process::id(),
            attempt: format!("{safe}-{}-{}-{n}", std::process::id(), now.as_nanos()),
            host,
            started: now.as_secs(),
        }
    }

    fn to_text(&self) -> String {
        format!("pid={}\nhost={}\nstarted={}\nattempt={}\n", self.pid, self.host, self.started, self.attempt)
    }

    fn parse(text: &str) -> Option<Holder> {
        let field = |k: &str| {
            text.lines().find_map(|l| l.strip_prefix(k).and_then(|r| r.strip_prefix('='))).map(str::to_string)
        };
        Some(Holder {
            pid: field("pid")?.parse().ok()?,
            host: field("host")?,
            started: field("started")?.parse().ok()?,
            attempt: field("attempt")?,
        })
    }
}

impl std::fmt::Display for Holder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "process {} on {} (started at {} s since 1970)", self.pid, self.host, self.started)
    }
}

/// This machine's hostname (empty names become `unknown`).
pub fn hostname() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .ok()
        .or_else(|| std::env::var("HOSTNAME").ok())
        .map(|h| h.trim().to_string())
        .filter(|h| !h.is_empty())
        .unwrap_or_else(|| "unknown".into())
}

/// Whether process `pid` of this host is alive: `/proc/PID` exists and is no zombie. Where
/// `/proc` is missing (not Linux), every process counts as alive and only the heartbeat
/// timeout frees a lock.
fn process_alive(pid: u32) -> bool {
    if !Path::new("/proc/self").exists() {
        return true;
    }
    match std::fs::read_to_string(format!("/proc/{pid}/stat")) {
        // The state is the field after the parenthesised command name.
        Ok(stat) => !matches!(
            stat.rsplit(')').next().map(str::trim_start).and_then(|s| s.chars().next()),
            Some('Z' | 'X')
        ),
        Err(_) => false,
    }
}

/// Why a lock found in place may be taken over, or `None` while its holder counts as alive.
fn stale_because(path: &Path, text: &str) -> Option<String> {
    let age = std::fs::metadata(path)
        .and_then(|m| m.modified())
        .ok()
        .and_then(|t| SystemTime::now().duration_since(t).ok())
        .unwrap_or_default();
    if age > STALE_AFTER {
        return Some(format!(
            "its heartbeat is {} s old (stale after {} s)",
            age.as_secs(),
            STALE_AFTER.as_secs()
        ));
    }
    let holder = Holder::parse(text)?;
    (holder.host == hostname() && !process_alive(holder.pid))
        .then(|| format!("its {holder} is no longer running"))
}

/// How long a lock may stay without a holder's text before its creator counts as dead (it
/// writes the text right after creating the file: microseconds).
const TORN_GRACE: Duration = Duration::from_secs(1);

/// The lock's text; an empty or unreadable one (just created, or its creator killed between
/// creating and writing it: the window of a flaky take-over) is read again until it parses or
/// `TORN_GRACE` has passed.
fn holder_text(path: &Path) -> String {
    let started = std::time::Instant::now();
    loop {
        let text = std::fs::read_to_string(path).unwrap_or_default();
        if Holder::parse(&text).is_some() || started.elapsed() >= TORN_GRACE || !path.exists() {
            return text;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Why a lock with no holder's text after `TORN_GRACE` may be taken over.
fn torn_because(text: &str) -> Option<String> {
    Holder::parse(text).is_none().then(|| {
        format!(
            "it names no holder {} s after it was created (its creator died while writing it)",
            TORN_GRACE.as_secs()
        )
    })
}

/// What `acquire` found.
pub enum Acquired {
    /// The lock is ours until the `Lock` is released or dropped.
    Taken(Lock),
    /// A live process holds it (its lock text, parsed when it could be).
    Held(Option<Holder>),
}

/// A held lock; its heartbeat thread runs until `release` (or drop).
pub struct Lock {
    path: PathBuf,
    holder: Holder,
    stop: Option<mpsc::Sender<()>>,
    heartbeat: Option<JoinHandle<()>>,
    /// Why a previous holder's lock was taken over, if it was.
    pub took_over: Option<String>,
}

/// Takes the lock at `path` for `holder`, taking over a stale one.
pub fn acquire(path: &Path, holder: &Holder) -> std::io::Result<Acquired> {
    let mut took_over = None;
    // Three rounds: a stale lock moved away in one may be re-taken by someone else at once.
    for _ in 0..3 {
        if create_with_text(path, holder)? {
            return Ok(Acquired::Taken(Lock::start(path, holder, took_over)));
        }
        let text = holder_text(path);
        match stale_because(path, &text).or_else(|| torn_because(&text)) {
            Some(why) => match take_over(path, &text, holder)? {
                TakeOver::Removed => took_over = Some(why),
                TakeOver::Gone => {}
                TakeOver::Live(h) => return Ok(Acquired::Held(h)),
            },
            None => return Ok(Acquired::Held(Holder::parse(&text))),
        }
    }
    let text = std::fs::read_to_string(path).unwrap_or_default();
    Ok(Acquired::Held(Holder::parse(&text)))
}

/// Creates the lock at `path` holding `holder`'s text, whole: the text is written to a file
/// of this attempt's own and hard-linked into place (a link, like O_EXCL, fails when the
/// lock exists), so no process ever sees a lock without its holder. Where the file system
/// has no hard links it falls back to `create_new` and a write. False: a lock is in place.
fn create_with_text(path: &Path, holder: &Holder) -> std::io::Result<bool> {
    let staged = path.with_extension(format!("new.{}", holder.attempt));
    let mut f = std::fs::File::create(&staged)?;
    f.write_all(holder.to_text().as_bytes())?;
    f.sync_all()?;
    drop(f);
    let linked = std::fs::hard_link(&staged, path);
    let _ = std::fs::remove_file(&staged);
    match linked {
        Ok(()) => Ok(true),
        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => Ok(false),
        Err(_) => match std::fs::OpenOptions::new().write(true).create_new(true).open(path) {
            Ok(mut f) => {
                f.write_all(holder.to_text().as_bytes())?;
                f.sync_all()?;
                Ok(true)
            }
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => Ok(false),
            Err(e) => Err(e),
        },
    }
}

/// What `take_over` did.
enum TakeOver {
    /// The stale lock was moved away and removed.
    Removed,
    /// No lock was there any more (another process took it over first).
    Gone,
    /// The lock in place was not the stale one judged but a live holder's (another process
    /// took over in between and holds it now): it was put back.
    Live(Option<Holder>),
}

/// Removes the lock at `path` judged stale from its text `judged`. It is renamed away first
/// (of two processes taking over at once, one rename fails) and then compared with the
/// judged text: between the judgement and the rename another process may have taken the
/// stale lock over and created its own, which is then linked back into place, not removed
/// (lock texts are unique to an attempt, so equal texts are the same lock).
fn take_over(path: &Path, judged: &str, holder: &Holder) -> std::io::Result<TakeOver> {
    let aside = path.with_extension(format!("stale.{}", holder.attempt));
    if std::fs::rename(path, &aside).is_err() {
        return Ok(TakeOver::Gone);
    }
    let moved = std::fs::read_to_string(&aside).unwrap_or_default();
    if moved == judged {
        std::fs::remove_file(&aside)?;
        // A holder killed between linking its lock into place and removing its staged copy
        // (`create_with_text`) left that copy behind: it goes with the lock.
        if let Some(dead) = Holder::parse(judged) {
            let _ = std::fs::remove_file(path.with_extension(format!("new.{}", dead.attempt)));
        }
        return Ok(TakeOver::Removed);
    }
    // Back into place unless a third process has created a lock in the instant between.
    let _ = std::fs::hard_link(&aside, path);
    std::fs::remove_file(&aside)?;
    Ok(TakeOver::Live(Holder::parse(&moved)))
}

impl Lock {
    fn start(path: &Path, holder: &Holder, took_over: Option<String>) -> Lock {
        let (stop, ticks) = mpsc::channel::<()>();
        let (p, me) = (path.to_path_buf(), holder.attempt.clone());
        let heartbeat = std::thread::spawn(move || {
            while let Err(mpsc::RecvTimeoutError::Timeout) = ticks.recv_timeout(HEARTBEAT_INTERVAL) {
                // Refresh only a lock that is still ours (a taken-over one is left alone; a
                // missing one may be on its way back from a mistaken take-over: `take_over`).
                match std::fs::read_to_string(&p) {
                    Ok(t) if Holder::parse(&t).is_some_and(|h| h.attempt == me) => {}
                    Err(e) if e.kind() == std::io::ErrorKind::NotFound => continue,
                    _ => return,
                }
                if let Ok(f) = std::fs::OpenOptions::new().write(true).open(&p) {
                    let _ = f.set_modified(SystemTime::now());
                }
            }
        });
        Lock {
            path: path.to_path_buf(),
            holder: holder.clone(),
            stop: Some(stop),
            heartbeat: Some(heartbeat),
            took_over,
        }
    }

    /// Stops the heartbeat and removes the lock if it is still ours.
    pub fn release(mut self) {
        self.finish();
    }

    fn finish(&mut self) {
        if let Some(stop) = self.stop.take() {
            let _ = stop.send(());
        }
        if let Some(h) = self.heartbeat.take() {
            let _ = h.join();
        }
        let ours = std::fs::read_to_string(&self.path)
            .is_ok_and(|t| Holder::parse(&t).is_some_and(|h| h.attempt == self.holder.attempt));
        if ours {
            let _ = std::fs::remove_file(&self.path);
        }
    }
}

impl Drop for Lock {
    fn drop(&mut self) {
        self.finish();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_lock_is_exclusive_until_released_and_a_dead_holder_is_taken_over() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("p.lock");
        let (a, b) = (Holder::me(), Holder::me());
        assert_ne!(a.attempt, b.attempt, "two attempts of one process have their own names");
        let Acquired::Taken(lock) = acquire(&path, &a).unwrap() else { panic!("a free lock is taken") };
        // The same process is alive: the second attempt leaves the point to the first.
        match acquire(&path, &b).unwrap() {
            Acquired::Held(Some(h)) => assert_eq!(h, a),
            _ => panic!("a live holder's lock was taken"),
        }
        lock.release();
        assert!(!path.exists(), "release removes the lock");
        // A holder on this host whose process has exited (a child, reaped): taken over.
        let mut child = std::process::Command::new("true").spawn().unwrap();
        let dead = child.id();
        child.wait().unwrap();
        let ghost = Holder { pid: dead, ..Holder::me() };
        std::fs::write(&path, ghost.to_text()).unwrap();
        let Acquired::Taken(lock) = acquire(&path, &b).unwrap() else {
            panic!("a dead holder's lock was kept")
        };
        assert!(lock.took_over.as_deref().unwrap().contains("no longer running"));
        drop(lock);
        // Another host's lock: live while its heartbeat is fresh, stale once it is old.
        let remote = Holder { host: "elsewhere".into(), pid: 1, ..Holder::me() };
        std::fs::write(&path, remote.to_text()).unwrap();
        assert!(matches!(acquire(&path, &b).unwrap(), Acquired::Held(Some(_))));
        let old = SystemTime::now() - STALE_AFTER - Duration::from_secs(5);
        std::fs::OpenOptions::new().write(true).open(&path).unwrap().set_modified(old).unwrap();
        let Acquired::Taken(lock) = acquire(&path, &b).unwrap() else { panic!("a stale lock was kept") };
        assert!(lock.took_over.as_deref().unwrap().contains("heartbeat"));
    }

    /// A lock left empty (its creator killed between creating and writing it: the window of
    /// a flaky take-over in tests/sweep_cluster.rs) is taken over after `TORN_GRACE`, not left
    /// to a holder that does not exist; a lock whose text comes within the grace is respected.
    #[test]
    fn an_empty_lock_is_taken_over_after_its_grace() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("p.lock");
        std::fs::write(&path, "").unwrap();
        let Acquired::Taken(lock) = acquire(&path, &Holder::me()).unwrap() else {
            panic!("an empty lock was left to nobody")
        };
        assert!(lock.took_over.as_deref().unwrap().contains("names no holder"));
        drop(lock);
        std::fs::write(&path, "").unwrap();
        let (writer, holder) = (path.clone(), Holder::me());
        let late = std::thread::spawn(move || {
            std::thread::sleep(Duration::from_millis(100));
            std::fs::write(&writer, holder.to_text()).unwrap();
        });
        assert!(matches!(acquire(&path, &Holder::me()).unwrap(), Acquired::Held(Some(_))));
        late.join().unwrap();
    }

    /// The race of two take-overs: B judges a dead holder's lock stale, A takes it over and
    /// holds it, and only then does B act on its judgement. B must find A's lock and leave it
    /// in place (before, B's rename removed A's fresh lock and both ran the point).
    #[test]
    fn a_late_take_over_leaves_the_new_holders_lock() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("p.lock");
        let mut child = std::process::Command::new("true").spawn().unwrap();
        let dead = child.id();
        child.wait().unwrap();
        let ghost = Holder { pid: dead, ..Holder::me() };
        std::fs::write(&path, ghost.to_text()).unwrap();
        let (a, b) = (Holder::me(), Holder::me());
        let judged = holder_text(&path);
        assert!(stale_because(&path, &judged).is_some(), "B's judgement: the ghost is stale");
        let Acquired::Taken(lock) = acquire(&path, &a).unwrap() else { panic!("A takes the stale lock") };
        match take_over(&path, &judged, &b).unwrap() {
            TakeOver::Live(Some(h)) => assert_eq!(h, a, "B sees A as the holder"),
            _ => panic!("B removed A's lock"),
        }
        let now = Holder::parse(&std::fs::read_to_string(&path).unwrap()).unwrap();
        assert_eq!(now, a, "A's lock is back in place");
        assert!(matches!(acquire(&path, &b).unwrap(), Acquired::Held(Some(h)) if h == a));
        let leftovers = std::fs::read_dir(dir.path()).unwrap().count();
        assert_eq!(leftovers, 1, "no staged or moved-aside file is left");
        lock.release();
        assert!(!path.exists());
    }
}
