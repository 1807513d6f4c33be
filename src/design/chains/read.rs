//! Reading a design of several chains back (`softfold simulate design.json`): every chain's
//! sequence, and where the assembly lays it.
use serde::Deserialize;

use crate::shape::RigidMotion;
use crate::sim::{Sequence, SimError};

/// One chain of a design.json (or prediction.json) of several chains.
#[derive(Clone, Debug)]
pub struct ChainSequence {
    /// What its design was made for: a shape, or a piece of one (`SHAPE/K`).
    pub piece: String,
    pub sequence: Sequence,
    /// Where the assembly lays its simulated cells, scaled by `scale_target_per_m`, in the whole
    /// target's world frame; absent in a prediction.
    pub pose: Option<RigidMotion>,
    /// Target units per simulation metre of every chain of the assembly.
    pub scale_target_per_m: f64,
    /// Where the assembly lays its cells, in the whole target's source frame (`placed`).
    pub placed_target: Option<Vec<[f64; 2]>>,
}

#[derive(Deserialize)]
struct File {
    chains: Vec<serde_json::Value>,
    target: FileTarget,
}

#[derive(Deserialize)]
struct FileTarget {
    scale_target_per_m: f64,
}

#[derive(Deserialize)]
struct Entry {
    piece: String,
    #[serde(default)]
    pose: Option<FilePose>,
    #[serde(default)]
    placed: Option<FilePlaced>,
}

#[derive(Deserialize)]
struct FilePlaced {
    centers_target: Vec<[f64; 2]>,
}

#[derive(Deserialize)]
struct FilePose {
    rotation_deg: f64,
    translation_target: [f64; 2],
}

/// The fields of a chain's entry that say where the assembly lays it, not what it is.
const ASSEMBLY_FIELDS: [&str; 5] = ["shape", "piece", "pose", "placed", "laid"];

/// A chain's entry without [`ASSEMBLY_FIELDS`]: its own design, as a one-chain design.json (or
/// prediction.json) has it.
fn own_design(mut chain: serde_json::Value) -> serde_json::Value {
    if let Some(fields) = chain.as_object_mut() {
        for key in ASSEMBLY_FIELDS {
            fields.remove(key);
        }
    }
    chain
}

/// The chains of a design of several chains, or `None` when `text` is not one (a SEQ.json, or
/// a design of one chain).
pub fn read_chains(text: &str) -> Result<Option<Vec<ChainSequence>>, SimError> {
    let invalid = |e: serde_json::Error| SimError::InvalidSequence(e.to_string());
    crate::input::check_unique_keys(text).map_err(invalid)?;
    let value: serde_json::Value = serde_json::from_str(text).map_err(invalid)?;
    let is_assembly = value.as_object().is_some_and(|o| {
        o.contains_key("chains")
            && (o.contains_key("softfold_design") || o.contains_key("softfold_prediction"))
    });
    if !is_assembly {
        return Ok(None);
    }
    let file: File = serde_json::from_value(value).map_err(invalid)?;
    let scale = file.target.scale_target_per_m;
    if !(scale.is_finite() && scale > 0.0) {
        return Err(SimError::InvalidSequence(format!(
            "target.scale_target_per_m must be a positive number, got {scale}"
        )));
    }
    file.chains
        .into_iter()
        .enumerate()
        .map(|(k, chain)| {
            let what = |e: String| SimError::InvalidSequence(format!("chain {}: {e}", k + 1));
            let entry: Entry =
                serde_json::from_value(chain.clone()).map_err(|e| what(e.to_string()))?;
            // The chain's own reason, without a second "invalid sequence:" before it.
            let sequence =
                Sequence::from_json(&own_design(chain).to_string()).map_err(|e| match e {
                    SimError::InvalidSequence(why) => what(why),
                    other => what(other.to_string()),
                })?;
            let pose = entry.pose.map(|p| RigidMotion {
                angle: p.rotation_deg.to_radians(),
                from: [0.0, 0.0],
                to: p.translation_target,
            });
            Ok(ChainSequence {
                piece: entry.piece,
                sequence,
                pose,
                scale_target_per_m: scale,
                placed_target: entry.placed.map(|p| p.centers_target),
            })
        })
        .collect::<Result<Vec<_>, _>>()
        .map(Some)
}
