//! Serve mode: one tracker frame through the brain, its commands in the
//! wire form, and the visit's input as the record will see it (the
//! customers as tracked, the robot as it acted).

use hri_policies::motion::{Point, Pose};
use hri_shared::command::{CommandBody, RobotCommand};
use hri_shared::sensor::{Role, SensorMessage, SpeechEvent, TrackFrame, TrackedPerson};

use super::{Agent, Produced, pose_of};
use crate::brain::{Command, Observation};

impl Agent {
    pub(super) fn serve_frame(&mut self, f: &TrackFrame, out: &mut Produced) {
        let robot = self.setup.robot.clone();
        let seen = f
            .people
            .iter()
            .find(|p| p.role == Role::Robot && p.id == robot)
            .or_else(|| f.people.iter().find(|p| p.role == Role::Robot));
        match seen {
            Some(r) => self.body.seen(f.t, pose_of(r)),
            None => self.body.advance(f.t),
        }
        let customer = follow(&f.people, self.customer_at);
        self.customer_at = customer.map(|c| (c.x, c.y));
        let others: Vec<Point> = f
            .people
            .iter()
            .filter(|p| p.role != Role::Robot && customer.is_none_or(|c| !std::ptr::eq(*p, c)))
            .map(|p| Point::new(p.x, p.y))
            .collect();
        let me = self.body.pose();
        let session = self.visit.as_ref().map(|v| v.id.clone());
        if let Some(brain) = &mut self.brain {
            let o = brain.tick(&Observation {
                t: f.t,
                heard: &self.heard,
                customer: customer.map(pose_of),
                me,
                moving: self.body.moving(),
                speaking: self.body.speaking(f.t),
                customer_speaking: false,
                others: &others,
            });
            self.heard.clear();
            self.stats.decisions += o.decisions.len() as u64;
            self.stats.predict_errors += o.errors.len() as u64;
            for e in &o.errors {
                tracing::warn!("decision failed: {e}");
            }
            let replan = o.acted.is_none();
            for c in o.commands {
                let body = self.command_body(f.t, c, replan);
                self.seq += 1;
                out.commands
                    .push(RobotCommand::new(self.seq, f.t, session.as_deref(), body));
            }
            out.decisions = o.decisions;
        }
        self.stats.commands += out.commands.len() as u64;
        let Some(v) = &mut self.visit else { return };
        // The record sees the customers as tracked and the robot as it is.
        let mut people: Vec<TrackedPerson> = f
            .people
            .iter()
            .filter(|p| p.role == Role::Customer)
            .cloned()
            .collect();
        let p = self.body.pose();
        people.push(TrackedPerson {
            id: robot.clone(),
            role: Role::Robot,
            x: p.x,
            y: p.y,
            theta: p.theta,
        });
        v.input
            .push(&SensorMessage::Tracks(TrackFrame { t: f.t, people }));
        let dead_reckoned = seen.is_none().then_some((p.x, p.y, p.theta));
        let msg = SensorMessage::Tracks(f.clone());
        Self::log(&mut self.stats, v, |l| l.sensor(msg, dead_reckoned));
        for d in &out.decisions {
            Self::log(&mut self.stats, v, |l| l.decision(d));
        }
        for c in &out.commands {
            Self::log(&mut self.stats, v, |l| l.command(c));
            if let CommandBody::Say { text } = &c.body {
                // The robot's own words, dated at their end like a
                // recognizer would.
                let end = c.t
                    + self.setup.brain.speech_rate.recip() * text.split_whitespace().count() as f64;
                v.input.push(&SensorMessage::Speech(SpeechEvent {
                    t_start: c.t,
                    t_end: if end.is_finite() { end } else { c.t },
                    speaker: robot.clone(),
                    role: Role::Robot,
                    text: text.clone(),
                }));
            }
        }
    }

    fn command_body(&mut self, t: f64, c: Command, replan: bool) -> CommandBody {
        match c {
            Command::Say { text } => {
                self.body.say(t, &text);
                CommandBody::Say { text }
            }
            Command::GoTo { x, y, theta } => {
                self.body.go_to(Pose { x, y, theta });
                CommandBody::GoTo {
                    x,
                    y,
                    theta,
                    replan,
                }
            }
            Command::Point {
                behaviour,
                x,
                y,
                utterance,
            } => CommandBody::Point {
                pointing: behaviour.pointing,
                descriptive: behaviour.descriptive,
                x,
                y,
                utterance,
            },
        }
    }
}

/// The customer the robot attends to: the one nearest where it last was,
/// the first one tracked when it is new.
fn follow(people: &[TrackedPerson], last: Option<(f64, f64)>) -> Option<&TrackedPerson> {
    let customers = people.iter().filter(|p| p.role == Role::Customer);
    match last {
        None => customers.into_iter().next(),
        Some((x, y)) => customers.min_by(|a, b| {
            let d = |p: &TrackedPerson| (p.x - x).powi(2) + (p.y - y).powi(2);
            d(a).total_cmp(&d(b))
        }),
    }
}
