//! The crowd report as Markdown, and the ch. 4.7.3 trends checked on it.

use std::fmt::Write as _;

use super::crowd::{CrowdReport, DENSITIES, Shares};
use super::model::Behaviour;
use super::scenario::{Ratios, Scenario};

/// One trend of thesis 4.7.3 and whether the simulated crowds show it.
#[derive(Debug, Clone, PartialEq)]
pub struct Trend {
    /// The thesis's claim, e.g. "closed -> gaze only at every density".
    pub claim: &'static str,
    /// Whether the report's shares show it.
    pub holds: bool,
    /// The figures the verdict rests on.
    pub detail: String,
}

fn share(s: Option<&Shares>, f: impl Fn(&Shares) -> f64) -> f64 {
    s.map_or(f64::NAN, f)
}

/// The trends, each with the figures it was judged on. "Majority" means
/// more than half of the scenes.
pub fn trends(report: &CrowdReport) -> Vec<Trend> {
    // Sparse: a fifth of the mall's crowd; crowded: twice it; extreme: the
    // densest batch of the sweep (0.7 people per square metre).
    let sparse = DENSITIES[0];
    let normal = report.hall.mean_people;
    let crowded = DENSITIES[3];
    let dense = DENSITIES[DENSITIES.len() - 1];
    let gaze = |s: &Shares| s.ratios.pointing[0];
    let casual = |s: &Shares| s.ratios.pointing[1];
    let precise = |s: &Shares| s.ratios.pointing[2];
    let desc = |s: &Shares| s.ratios.term[0];
    let all_densities = |scenario: Scenario, f: &dyn Fn(&Shares) -> f64| {
        DENSITIES
            .iter()
            .map(|&d| share(report.at(d, scenario), f))
            .fold(f64::INFINITY, f64::min)
    };
    let mut out = Vec::new();
    for scenario in [Scenario::ClosedKnown, Scenario::ClosedUnknown] {
        let min_gaze = all_densities(scenario, &gaze);
        out.push(Trend {
            claim: "closed -> gaze only at every density",
            holds: min_gaze > 0.5,
            detail: format!("{}: lowest gaze share {min_gaze:.3}", scenario.title()),
        });
    }
    let ok_sparse = share(report.at(sparse, Scenario::OpenKnown), gaze);
    let ok_crowded = share(report.at(crowded, Scenario::OpenKnown), casual);
    out.push(Trend {
        claim: "open/known -> gaze when sparse, casual when crowded",
        holds: ok_sparse > 0.5 && ok_crowded > 0.5,
        detail: format!(
            "gaze share {ok_sparse:.3} at {sparse} people, casual share {ok_crowded:.3} at {crowded}"
        ),
    });
    let ok_p_normal = share(report.at(normal, Scenario::OpenKnown), precise);
    let ok_p_dense = share(report.at(dense, Scenario::OpenKnown), precise);
    out.push(Trend {
        claim: "open/known -> precise only in extremely crowded halls",
        holds: ok_p_normal < 0.05 && ok_p_dense > 0.5,
        detail: format!(
            "precise share {ok_p_normal:.3} at {normal} people, {ok_p_dense:.3} at {dense}"
        ),
    });
    let ou = report.at(normal, Scenario::OpenUnknown);
    let ou_casual_desc = share(ou, |s| s.behaviours[3]);
    out.push(Trend {
        claim: "open/unknown -> casual with a descriptive term",
        holds: ou_casual_desc > 0.5,
        detail: format!("casual+term share {ou_casual_desc:.3} at {normal} people"),
    });
    let ou_p_normal = share(ou, precise);
    let ou_p_dense = share(report.at(dense, Scenario::OpenUnknown), precise);
    let ou_desc_dense = share(report.at(dense, Scenario::OpenUnknown), desc);
    let ou_desc_all = all_densities(Scenario::OpenUnknown, &desc);
    out.push(Trend {
        claim: "unknown referents -> always a descriptive term",
        holds: ou_desc_all > 0.5 && all_densities(Scenario::ClosedUnknown, &desc) > 0.5,
        detail: format!("lowest open/unknown term share {ou_desc_all:.3}"),
    });
    out.push(Trend {
        claim: "open/unknown -> precise (with a term) when very crowded",
        holds: ou_p_dense > 0.5 && ou_p_dense > ou_p_normal && ou_desc_dense > 0.5,
        detail: format!(
            "precise share {ou_p_normal:.3} at {normal} people, {ou_p_dense:.3} at {dense} \
             (term share {ou_desc_dense:.3})"
        ),
    });
    let min_precise = all_densities(Scenario::Object, &precise);
    out.push(Trend {
        claim: "object -> precise at every density",
        holds: min_precise > 0.5,
        detail: format!("lowest precise share {min_precise:.3}"),
    });
    out
}

fn ratio_row(out: &mut String, scenario: &str, source: &str, r: &Ratios) {
    let [g, c, p] = r.pointing;
    let [d, n, x] = r.term;
    let _ = writeln!(
        out,
        "| {scenario} | {source} | {g:.3} | {c:.3} | {p:.3} | {d:.3} | {n:.3} | {x:.3} |"
    );
}

fn label(b: Behaviour) -> String {
    let p = format!("{:?}", b.pointing).to_lowercase();
    if b.descriptive {
        format!("{p}+term")
    } else {
        p
    }
}

/// The report as Markdown: tables beside 4.1/4.2, the density sweep, the
/// baseline, and the trends.
pub fn to_markdown(report: &CrowdReport) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "# Deictic behaviour on simulated crowds\n\n\
         Seed {}, {} scenes per batch, a {} m x {} m hall, {} people on average \
         (binomial head count, uniform positions, robot facing its listener 1 m away).\n",
        report.seed, report.scenes, report.hall.side, report.hall.side, report.hall.mean_people
    );
    out.push_str(
        "## Shares per scenario beside thesis tables 4.1 (people) and 4.2 (thesis model)\n\n\
         | Scenario | Source | Gaze | Casual | Precise | Desc. term | Name only | None |\n\
         |---|---|---|---|---|---|---|---|\n",
    );
    for s in &report.model {
        let t = s.scenario.title();
        ratio_row(&mut out, t, "this model", &s.ratios);
        ratio_row(
            &mut out,
            t,
            "thesis model (4.2)",
            &s.scenario.thesis_predicted(),
        );
        ratio_row(&mut out, t, "people (4.1)", &s.scenario.observed());
    }
    out.push_str(
        "\n## Object-reference baseline (understandability only)\n\n\
         | Scenario | Gaze | Casual | Precise | Desc. term | Name only | None |\n\
         |---|---|---|---|---|---|---|\n",
    );
    for s in &report.baseline {
        let [g, c, p] = s.ratios.pointing;
        let [d, n, x] = s.ratios.term;
        let _ = writeln!(
            out,
            "| {} | {g:.3} | {c:.3} | {p:.3} | {d:.3} | {n:.3} | {x:.3} |",
            s.scenario.title()
        );
    }
    out.push_str("\n## Person-reference model against crowd density\n\n| Mean people |");
    for b in Behaviour::ALL {
        let _ = write!(out, " {} |", label(b));
    }
    out.push_str(" Scenario | mean D_T (gaze) |\n|---|---|---|---|---|---|---|---|---|\n");
    for (density, row) in &report.sweep {
        for s in row {
            let _ = write!(out, "| {density} |");
            for v in s.behaviours {
                let _ = write!(out, " {v:.3} |");
            }
            let _ = writeln!(out, " {} | {:.2} |", s.scenario.title(), s.mean_d_t_gaze);
        }
    }
    out.push_str("\n## Trends of thesis 4.7.3\n\n| Trend | Holds | Figures |\n|---|---|---|\n");
    for t in trends(report) {
        let holds = if t.holds { "yes" } else { "NO" };
        let _ = writeln!(out, "| {} | {holds} | {} |", t.claim, t.detail);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::super::crowd::crowd_report;
    use super::super::params::Params;
    use super::*;

    #[test]
    fn simulated_crowds_show_the_trends_of_4_7_3() {
        let report = crowd_report(11, 300, &Params::default()).expect("generated scenes are valid");
        let trends = trends(&report);
        assert_eq!(trends.len(), 8);
        for t in &trends {
            assert!(t.holds, "{}: {}", t.claim, t.detail);
        }
        // At the mall's density the open scenarios split the way table 4.2
        // does: mostly casual, some gaze when the referent is known.
        let ok = report
            .model
            .iter()
            .find(|s| s.scenario == Scenario::OpenKnown);
        let ok = ok.expect("all scenarios");
        assert!(ok.ratios.pointing[1] > 0.5 && ok.ratios.pointing[0] > 0.1);
        assert_eq!(ok.ratios.term[1], 1.0);
        // The baseline never weighs politeness: precise for everyone.
        assert!(report.baseline.iter().all(|s| s.ratios.pointing[2] == 1.0));
    }

    #[test]
    fn reports_are_reproducible_by_seed() {
        let p = Params::default();
        let a = crowd_report(5, 20, &p).expect("valid");
        let b = crowd_report(5, 20, &p).expect("valid");
        let c = crowd_report(6, 20, &p).expect("valid");
        assert_eq!(to_markdown(&a), to_markdown(&b));
        assert_ne!(a, c);
    }
}
