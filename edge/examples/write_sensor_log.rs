//! Writes a short sensor log (one customer, one clerk, one utterance) to
//! the path given, for trying `hri replay` and `hri log publish`.
//!
//! `cargo run -p hri-edge --example write_sensor_log -- /tmp/visit.mcap`

use hri_shared::sensor::SensorLogWriter;
use hri_shared::sensor::{
    Role, SensorMessage, SessionEvent, SessionEventKind, SpeechEvent, TrackFrame, TrackedPerson,
};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::args()
        .nth(1)
        .ok_or("usage: write_sensor_log OUT.mcap")?;
    let mut w = SensorLogWriter::create(path.as_ref())?;
    let session = |t, event| {
        SensorMessage::Session(SessionEvent {
            t,
            event,
            session: "store-a/20261213/0001".into(),
            store: "store-a".into(),
        })
    };
    w.write(&session(0.0, SessionEventKind::Begin))?;
    for i in 0..200 {
        let t = 0.05 * f64::from(i);
        let person = |id: &str, role, x, y| TrackedPerson {
            id: id.into(),
            role,
            x,
            y,
            theta: 0.0,
        };
        w.write(&SensorMessage::Tracks(TrackFrame {
            t,
            people: vec![
                person("1", Role::Customer, 0.5 * t, 1.0),
                person("2", Role::Shopkeeper, 4.0, 1.0),
            ],
        }))?;
        if i == 100 {
            w.write(&SensorMessage::Speech(SpeechEvent {
                t_start: t - 1.2,
                t_end: t,
                speaker: "2".into(),
                role: Role::Shopkeeper,
                text: "may i help you".into(),
            }))?;
        }
    }
    w.write(&session(10.0, SessionEventKind::End))?;
    w.close()?;
    Ok(())
}
