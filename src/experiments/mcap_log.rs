//! One MCAP file per closed-loop run (readable by Foxglove): JSON messages with JSON-schema on
//! `/joint_states` (executed q [rad]), `/reference` (the policy's reference [rad]), `/torque`
//! (applied tau [N m]), at 200 Hz, and `/metrics` (the run's figures, once, at the end).
//! Chunks are uncompressed (no C compression library needed). Written to a temporary file, then
//! renamed.
use std::collections::BTreeMap;
use std::io::BufWriter;
use std::path::Path;

use crate::closed_loop::{Metrics, Record};

const VECTOR_SCHEMA: &str = r#"{"type":"object","properties":{"t":{"type":"number","description":"time [s]"},"values":{"type":"array","items":{"type":"number"},"description":"one per joint, kinematic order joint_1, 2, 7, 3, 4, 5, 6"}}}"#;

/// Writes `rec` (and `metrics`) to `path`.
pub fn write(path: &Path, rec: &Record, metrics: &Metrics) -> Result<(), String> {
    let err = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(|e| err(&e))?;
    }
    let tmp = path.with_extension("mcap.tmp");
    {
        let file = std::fs::File::create(&tmp).map_err(|e| err(&e))?;
        let mut w = mcap::WriteOptions::new().compression(None).profile("").create(BufWriter::new(file)).map_err(|e| err(&e))?;
        let vec_schema = w.add_schema("psm.JointVector", "jsonschema", VECTOR_SCHEMA.as_bytes()).map_err(|e| err(&e))?;
        let metrics_schema = w.add_schema("psm.Metrics", "jsonschema", br#"{"type":"object"}"#).map_err(|e| err(&e))?;
        let meta = BTreeMap::new();
        let topics: Vec<u16> = ["/joint_states", "/reference", "/torque"].iter().map(|t| w.add_channel(vec_schema, t, "json", &meta)).collect::<Result<_, _>>().map_err(|e| err(&e))?;
        let metrics_ch = w.add_channel(metrics_schema, "/metrics", "json", &meta).map_err(|e| err(&e))?;
        let mut seq = 0u32;
        for k in (0..rec.t.len()).step_by(5) {
            let ns = (rec.t[k] * 1e9).round() as u64;
            for (ch, values) in topics.iter().zip([&rec.q[k], &rec.q_ref[k], &rec.tau[k]]) {
                let msg = serde_json::to_vec(&serde_json::json!({ "t": rec.t[k], "values": values })).expect("serialisable");
                w.write_to_known_channel(&mcap::records::MessageHeader { channel_id: *ch, sequence: seq, log_time: ns, publish_time: ns }, &msg).map_err(|e| err(&e))?;
                seq += 1;
            }
        }
        let end = (rec.t[rec.t.len() - 1] * 1e9).round() as u64;
        let msg = serde_json::to_vec(metrics).expect("serialisable");
        w.write_to_known_channel(&mcap::records::MessageHeader { channel_id: metrics_ch, sequence: seq, log_time: end, publish_time: end }, &msg).map_err(|e| err(&e))?;
        w.finish().map_err(|e| err(&e))?;
    }
    std::fs::rename(&tmp, path).map_err(|e| err(&e))
}
