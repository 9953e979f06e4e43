//! Sensor logs (spec/sensor-log.md): the tracker's 20 Hz frames with
//! position noise, dropouts and id swaps, recognized speech and the
//! simulator's truth, written as MCAP with a JSON schema per channel.

use std::collections::BTreeMap;
use std::io::{Seek, Write};

use hri_shared::record::Meaning;
use rand::Rng;
use serde_json::{Value, json};

use crate::params::TrackerParams;
use crate::session::session_rng;
use crate::walk::{Pose, normal};

/// True positions at one tracker frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    pub t: f64,
    pub customer: Option<Pose>,
    pub clerk: Pose,
}

#[derive(Debug, Clone, PartialEq)]
pub struct SpeechMsg {
    pub t_start: f64,
    pub t_end: f64,
    pub role: &'static str,
    pub text: String,
}

#[derive(Debug, Clone, PartialEq)]
pub struct TruthMsg {
    pub t: f64,
    pub role: &'static str,
    pub meaning: Meaning,
    pub clean: String,
}

impl TruthMsg {
    pub fn new(t: f64, role: &'static str, m: &Meaning, clean: &str) -> Self {
        Self {
            t,
            role,
            meaning: m.clone(),
            clean: clean.to_owned(),
        }
    }
}

/// What the shop's sensors saw during one visit, before tracker noise.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SensorLog {
    pub session: String,
    pub store: String,
    pub begin: f64,
    pub end: f64,
    pub clerk_role: &'static str,
    pub seed: u64,
    pub index: u64,
    pub frames: Vec<Frame>,
    pub speech: Vec<SpeechMsg>,
    pub truth: Vec<TruthMsg>,
}

#[derive(Debug, thiserror::Error)]
pub enum LogError {
    #[error("mcap: {0}")]
    Mcap(#[from] mcap::McapError),
    #[error("json: {0}")]
    Json(#[from] serde_json::Error),
}

fn schema(props: Value, required: &[&str]) -> Value {
    json!({"type": "object", "properties": props, "required": required})
}

fn ns(t: f64) -> u64 {
    (t.max(0.0) * 1e9).round() as u64
}

struct Channels {
    session: u16,
    tracks: u16,
    speech: u16,
    truth: u16,
}

fn channels<W: Write + Seek>(w: &mut mcap::Writer<W>) -> Result<Channels, LogError> {
    let num = json!({"type": "number"});
    let st = json!({"type": "string"});
    let nst = json!({"type": ["string", "null"]});
    let defs = [
        (
            "/hri/session",
            "hri.Session",
            schema(
                json!({"t": num, "event": {"enum": ["begin", "end"]}, "session": st, "store": st}),
                &["t", "event", "session", "store"],
            ),
        ),
        (
            "/hri/tracks",
            "hri.Tracks",
            schema(
                json!({"t": num, "people": {"type": "array", "items": schema(json!({"id": st, "role": st, "x": num, "y": num, "theta": num}), &["id", "role", "x", "y", "theta"])}}),
                &["t", "people"],
            ),
        ),
        (
            "/hri/speech",
            "hri.Speech",
            schema(
                json!({"t_start": num, "t_end": num, "speaker": st, "role": st, "text": st}),
                &["t_start", "t_end", "speaker", "role", "text"],
            ),
        ),
        (
            "/hri/truth",
            "hri.Truth",
            schema(
                json!({"t": num, "speaker": st, "intent": st, "topic": nst, "product": nst, "clean_text": st}),
                &["t", "speaker", "intent", "clean_text"],
            ),
        ),
    ];
    let mut ids = [0u16; 4];
    for (i, (topic, name, s)) in defs.iter().enumerate() {
        let sid = w.add_schema(name, "jsonschema", &serde_json::to_vec(s)?)?;
        ids[i] = w.add_channel(sid, topic, "json", &BTreeMap::new())?;
    }
    Ok(Channels {
        session: ids[0],
        tracks: ids[1],
        speech: ids[2],
        truth: ids[3],
    })
}

/// A tracked person: the id changes on a swap, frames go missing in a dropout.
struct Track {
    id: u32,
    dropout_until: f64,
}

impl Track {
    fn observe<R: Rng + ?Sized>(
        &mut self,
        t: f64,
        p: &TrackerParams,
        next_id: &mut u32,
        rng: &mut R,
    ) -> bool {
        if rng.random_bool(p.id_swap.clamp(0.0, 1.0)) {
            self.id = *next_id;
            *next_id += 1;
        }
        if rng.random_bool(p.dropout.clamp(0.0, 1.0)) {
            self.dropout_until = t + rng.random_range(0.1..0.8);
        }
        t >= self.dropout_until
    }
}

/// Writes the log as MCAP; the same log, params and seed give the same bytes.
pub fn write_mcap<W: Write + Seek>(
    log: &SensorLog,
    p: &TrackerParams,
    out: W,
) -> Result<(), LogError> {
    let mut rng = session_rng(log.seed, log.index, 1);
    let mut w = mcap::WriteOptions::new().compression(None).create(out)?;
    let ch = channels(&mut w)?;
    let mut seq = 0u32;
    let mut put =
        |w: &mut mcap::Writer<W>, channel: u16, t: f64, v: Value| -> Result<(), LogError> {
            seq += 1;
            let header = mcap::records::MessageHeader {
                channel_id: channel,
                sequence: seq,
                log_time: ns(t),
                publish_time: ns(t),
            };
            w.write_to_known_channel(&header, &serde_json::to_vec(&v)?)?;
            Ok(())
        };
    let ev =
        |t: f64, e: &str| json!({"t": t, "event": e, "session": log.session, "store": log.store});
    put(&mut w, ch.session, log.begin, ev(log.begin, "begin"))?;
    let mut next_id = 3;
    let mut cust = Track {
        id: 1,
        dropout_until: 0.0,
    };
    let mut clerk = Track {
        id: 2,
        dropout_until: 0.0,
    };
    let (mut si, mut ti) = (0, 0);
    let step = 1.0 / p.hz.max(1.0);
    let mut next_frame = log.begin;
    for f in &log.frames {
        // Speech and truth messages in time order between frames.
        while si < log.speech.len() && log.speech[si].t_end <= f.t {
            let s = &log.speech[si];
            let speaker = if s.role == "customer" {
                cust.id
            } else {
                clerk.id
            };
            put(
                &mut w,
                ch.speech,
                s.t_end,
                json!({"t_start": s.t_start, "t_end": s.t_end, "speaker": speaker.to_string(), "role": s.role, "text": s.text}),
            )?;
            si += 1;
        }
        while ti < log.truth.len() && log.truth[ti].t <= f.t {
            let m = &log.truth[ti];
            put(
                &mut w,
                ch.truth,
                m.t,
                json!({"t": m.t, "speaker": m.role, "intent": m.meaning.intent, "topic": m.meaning.topic, "product": m.meaning.product, "clean_text": m.clean}),
            )?;
            ti += 1;
        }
        if f.t + 1e-9 < next_frame {
            continue;
        }
        next_frame += step;
        let mut people = Vec::new();
        let mut add = |tr: &mut Track, pose: &Pose, role: &str, rng: &mut _| {
            if tr.observe(f.t, p, &mut next_id, rng) {
                people.push(json!({
                    "id": tr.id.to_string(),
                    "role": role,
                    "x": pose.x + p.noise * normal(rng),
                    "y": pose.y + p.noise * normal(rng),
                    "theta": pose.theta + p.theta_noise * normal(rng),
                }));
            }
        };
        if let Some(c) = &f.customer {
            add(&mut cust, c, "customer", &mut rng);
        }
        add(&mut clerk, &f.clerk, log.clerk_role, &mut rng);
        put(&mut w, ch.tracks, f.t, json!({"t": f.t, "people": people}))?;
    }
    put(&mut w, ch.session, log.end, ev(log.end, "end"))?;
    w.finish()?;
    Ok(())
}
