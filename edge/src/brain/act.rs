//! Carrying out a decision: the typical utterance, the proxemics goal of
//! the target formation (re-planned while driving, fig. 2.12), and a
//! pointing gesture for a product introduced from afar (ch. 4).

use std::collections::BTreeMap;

use hri_policies::actions::Side;
use hri_policies::deictic::{self, refer_to_product};
use hri_policies::motion::{self, FormationKind, Point, robot_goal};
use hri_shared::record::Actor;

use super::command::{Command, LoggedStep};
use super::history::{Kind, Step};
use super::{Brain, Drive, Observation, Output, Pending};

pub(super) fn logged(s: Option<&Step>) -> LoggedStep {
    match s {
        None => LoggedStep {
            side: None,
            kind: "pad",
            index: None,
            text: None,
        },
        Some(s) => LoggedStep {
            side: Some(match s.side {
                Side::Customer => "customer",
                Side::Clerk => "clerk",
            }),
            kind: match s.kind {
                Kind::Action(_) => "action",
                Kind::Yield { .. } => "yield",
            },
            index: s.index,
            text: s.text().map(str::to_owned),
        },
    }
}

impl Brain {
    fn customer_motion(&self, o: &Observation<'_>) -> (Point, Point) {
        let c = self.customer.as_ref();
        let pos = c.and_then(|c| c.position()).unwrap_or(o.me.pos());
        let vel = c.map(|c| c.velocity()).unwrap_or_default();
        (pos, vel)
    }

    fn goal_for(&self, o: &Observation<'_>, target: &motion::Formation) -> Option<motion::Pose> {
        let (pos, vel) = self.customer_motion(o);
        robot_goal(
            target,
            pos,
            vel,
            o.me.pos(),
            &self.world.landmarks,
            &self.cfg.proxemics,
        )
        .map(|g| {
            let p = self.world.inside(g.pos());
            motion::Pose {
                x: p.x,
                y: p.y,
                theta: g.theta,
            }
        })
    }

    pub(super) fn execute(&mut self, o: &Observation<'_>, p: Pending, out: &mut Output) {
        let text = p.chosen.text.as_deref().filter(|t| !t.trim().is_empty());
        let target = p.chosen.target.clone();
        let goal = self.goal_for(o, &target);
        let moves = goal.is_some_and(|g| g.pos().dist(o.me.pos()) > self.cfg.replan_min_shift);
        // A move-only action to where the robot stands does nothing.
        if text.is_none() && !moves {
            return;
        }
        if let Some(t) = text {
            out.commands.push(Command::Say { text: t.to_owned() });
            self.speech = Some((o.t, false));
        } else {
            self.watch_from = Some(o.t);
        }
        if let Some(g) = goal {
            out.commands.push(Command::GoTo {
                x: g.x,
                y: g.y,
                theta: g.theta,
            });
        }
        if let Some(t) = text
            && let Some(point) = self.pointing(o, t, &target)
        {
            out.commands.push(point);
        }
        if text.is_some()
            && let Some(c) = p.chosen.cluster
        {
            self.memory.insert(c, p.chosen.target.target.as_deref());
        }
        let mut a = self.action(o, Actor::Robot, text);
        a.moved = moves;
        a.target_formation = Some(target.clone());
        out.acted = Some(self.history.push(Side::Clerk, a));
        self.warm_steps();
        self.my_goal = goal.map(|g| g.pos());
        // Only goals that follow the customer need re-planning.
        let follows = matches!(
            target.kind,
            FormationKind::FaceToFace | FormationKind::PresentObject
        );
        self.drive = goal.filter(|_| follows).map(|goal| Drive {
            target,
            goal,
            next: o.t + self.cfg.replan_every,
            started: false,
        });
    }

    /// A point command when the utterance names a product the robot will
    /// not be standing at.
    fn pointing(
        &self,
        o: &Observation<'_>,
        text: &str,
        target: &motion::Formation,
    ) -> Option<Command> {
        let product = self.world.product_in(text)?;
        if target.kind == FormationKind::PresentObject
            && target.target.as_deref() == Some(&product.id)
        {
            return None;
        }
        if product.pos.dist(o.me.pos()) < self.cfg.point_min_distance {
            return None;
        }
        let robot = deictic::Pose::new(o.me.x, o.me.y, o.me.theta);
        let at = deictic::Point::new(product.pos.x, product.pos.y);
        let people: Vec<deictic::Point> = o
            .others
            .iter()
            .map(|p| deictic::Point::new(p.x, p.y))
            .collect();
        let r = refer_to_product(
            robot,
            at,
            &product.label,
            &BTreeMap::new(),
            &people,
            &self.cfg.deictic,
        )
        .ok()?;
        Some(Command::Point {
            behaviour: r.behaviour,
            x: product.pos.x,
            y: product.pos.y,
            utterance: r.sentence,
        })
    }

    /// Every `replan_every` seconds while driving, a new goal towards the
    /// customer's projected position; the plan ends when the robot stops.
    pub(super) fn replan(&mut self, o: &Observation<'_>, out: &mut Output) {
        let Some(d) = &mut self.drive else { return };
        if o.moving {
            d.started = true;
        } else if d.started {
            self.drive = None;
            return;
        }
        if o.t < d.next || !o.moving {
            return;
        }
        let target = d.target.clone();
        let last = d.goal;
        let next = o.t + self.cfg.replan_every;
        let goal = self.goal_for(o, &target);
        let Some(d) = &mut self.drive else { return };
        d.next = next;
        if let Some(g) = goal
            && g.pos().dist(last.pos()) >= self.cfg.replan_min_shift
        {
            d.goal = g;
            self.my_goal = Some(g.pos());
            out.commands.push(Command::GoTo {
                x: g.x,
                y: g.y,
                theta: g.theta,
            });
        }
    }
}
