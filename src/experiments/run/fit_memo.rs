//! Fits shared within a process: a study that fits what another study of the same run has
//! already fitted (the Monte Carlo refits the paper's cases, `claims`' studies refit each other's
//! recordings) gets the first fit's result instead of fitting again. Algorithm 2's policy and
//! status are functions of its inputs alone (no clock, no randomness, no thread count in them),
//! so the result is the one the fit would give, bit for bit; only its report's timings are the
//! first fit's. The key is a SHA-256 of every input: the model (its full `Debug` text, whose
//! numbers print exactly), the configuration, and the time stamps' and joint angles' bits.
//!
//! No ask waits for another: two concurrent asks for one key may both fit (the same result; the
//! first stored is kept). Waiting would deadlock, since a fit runs rayon inside, and a thread
//! waiting in it may take up another study's ask for the key it is itself fitting.
use std::collections::HashMap;
use std::sync::{Mutex, MutexGuard, OnceLock};

use sha2::{Digest, Sha256};

use crate::phase_space::config::PsmConfig;
use crate::robot::Model;

/// A key: the SHA-256 of a fit's inputs.
type Key = [u8; 32];

/// The fits of this process so far, by key.
pub type Memo<T> = Mutex<HashMap<Key, T>>;

/// The key of a fit of `t` [s] and `q` [rad] on `model` under `config`.
pub fn key(model: &Model, t: &[f64], q: &[[f64; 7]], config: &PsmConfig) -> Key {
    let mut h = Sha256::new();
    h.update(format!("{model:?}\n{config:?}\n").as_bytes());
    h.update((t.len() as u64).to_le_bytes());
    for x in t.iter().chain(q.iter().flatten()) {
        h.update(x.to_bits().to_le_bytes());
    }
    h.finalize().into()
}

/// The value `fit` gives for `key`: the one stored by an earlier ask of this process, else
/// `fit`'s, stored (the lock is not held while it runs).
pub fn shared<T: Clone>(memo: &'static OnceLock<Memo<T>>, key: Key, fit: impl FnOnce() -> T) -> T {
    let map = memo.get_or_init(Default::default);
    if let Some(v) = lock(map).get(&key) {
        return v.clone();
    }
    let v = fit();
    lock(map).entry(key).or_insert(v).clone()
}

/// The map, also after a thread panicked while holding it (every entry is whole: one insert).
fn lock<T>(map: &Memo<T>) -> MutexGuard<'_, HashMap<Key, T>> {
    map.lock().unwrap_or_else(|e| e.into_inner())
}
