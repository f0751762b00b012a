//! Fits shared within a process: a study that fits what another study of the same run has
//! already fitted (the Monte Carlo refits the paper's cases, `claims`' studies refit each other's
//! recordings) gets the first fit's result instead of fitting again. A fit is a function of its
//! inputs alone (Algorithm 2 is deterministic: no clock, no randomness, no thread count in it),
//! so the result is the one the fit would give, bit for bit. The key is a SHA-256 of every input:
//! the model (its full `Debug` text, whose numbers print exactly), the configuration, and the
//! time stamps' and joint angles' bits. Concurrent asks for one key fit once; the others wait.
use std::collections::HashMap;
use std::sync::{Arc, Mutex, OnceLock};

use sha2::{Digest, Sha256};

use crate::phase_space::config::PsmConfig;
use crate::robot::Model;

/// A key: the SHA-256 of a fit's inputs.
type Key = [u8; 32];

/// The fits of this process so far, by key, each filled once.
pub type Memo<T> = Mutex<HashMap<Key, Arc<OnceLock<T>>>>;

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

/// The value `fit` gives for `key`, computed at the first ask of this process and cloned after.
pub fn shared<T: Clone + Send + Sync + 'static>(
    memo: &'static OnceLock<Memo<T>>,
    key: Key,
    fit: impl FnOnce() -> T,
) -> T {
    let cell = {
        let mut map = memo.get_or_init(Default::default).lock().unwrap_or_else(|e| e.into_inner());
        Arc::clone(map.entry(key).or_default())
    };
    cell.get_or_init(fit).clone()
}
