//! The serving agent under a crowded shop: simulated visits with 28 more
//! people walking about (30 tracked per 20 Hz frame), replayed as fast as
//! the agent takes them through the real loop (sanitizer, brain, tract,
//! Zenoh publication to a subscriber on loopback, visit MCAPs). Prints the
//! processing latency from taking a message to its decision and to its
//! published commands (the learned delay lies between and is in neither),
//! the CPU the loop needs per second of shop time, and peak memory.
//!
//! Beside the agent, in the same run: the model alone through tract (the
//! batch-1 plan the agent decides with, 2,000 decisions) and onnxruntime
//! on the same ONNX file (`policies/benches/peers/nn_peer.py`, `pip
//! install onnxruntime`), p50/p99 and the ratios.
//!
//! `cargo run --release -p hri-edge --features sim --example agent_bench -- [VISITS] [--model FILE] [--save-model FILE]`
//! (without --model, a DNN-3-AM is fitted on 60 simulated visits first,
//! and `--save-model` keeps it for the next run, so a profile of the run
//! is not mostly the fit; README's benchmark table says which profile its
//! figures use).

use std::hint::black_box;
use std::process::Command;
use std::time::{Duration, Instant};

use hri_edge::brain::BrainConfig;
use hri_edge::log::LogEntry;
use hri_edge::{Agent, AgentSetup};
use hri_edge::{Latencies, Wiring, run};
use hri_edge::{Pacing, ReplaySource, Source, SourceOptions, sim_log};
use hri_policies::abstraction::{SessionLog, StoreCalibration};
use hri_policies::motion::MotionConfig;
use hri_policies::nn::onnx::OnnxPredictor;
use hri_policies::predict::{Core, FitConfig, PredictorKind, Runtime, fit};
use hri_shared::config::{EdgeMode, StoreLayout};
use hri_shared::keys::Keys;
use hri_shared::sensor::{Role, TrackedPerson};
use hri_sim::human_sessions;
use hri_sim::{Interpreter, SimParams};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const EXTRA: usize = 28;
/// Decisions of the model alone, as the decision bench times them.
const MODEL_RUNS: usize = 2000;

/// CPU seconds (user + system) of this process so far, from /proc.
fn cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    let rest = stat.rsplit_once(')')?.1;
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks: f64 = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

fn peak_rss_mb() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let kb: f64 = s
        .lines()
        .find(|l| l.starts_with("VmHWM:"))?
        .split_whitespace()
        .nth(1)?
        .parse()
        .ok()?;
    Some(kb / 1024.0)
}

/// Walkers drifting about the floor, added to every tracker frame.
struct Crowd {
    people: Vec<(f64, f64, f64, f64)>,
    rng: ChaCha8Rng,
    w: f64,
    h: f64,
}

impl Crowd {
    fn new(w: f64, h: f64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let people = (0..EXTRA)
            .map(|_| {
                (
                    rng.random_range(0.5..w - 0.5),
                    rng.random_range(0.5..h - 0.5),
                    rng.random_range(-0.05..0.05),
                    rng.random_range(-0.05..0.05),
                )
            })
            .collect();
        Self { people, rng, w, h }
    }

    fn frame(&mut self, entry: &mut LogEntry) {
        let Ok(mut v) = serde_json::from_slice::<serde_json::Value>(&entry.data) else {
            return;
        };
        let Some(list) = v.get_mut("people").and_then(|p| p.as_array_mut()) else {
            return;
        };
        for (i, p) in self.people.iter_mut().enumerate() {
            p.2 += self.rng.random_range(-0.01..0.01);
            p.3 += self.rng.random_range(-0.01..0.01);
            p.0 = (p.0 + p.2).clamp(0.3, self.w - 0.3);
            p.1 = (p.1 + p.3).clamp(0.3, self.h - 0.3);
            let person = TrackedPerson {
                id: format!("x{i}"),
                role: if i % 2 == 0 {
                    Role::Customer
                } else {
                    Role::Unknown
                },
                x: p.0,
                y: p.1,
                theta: p.3.atan2(p.2),
            };
            list.push(serde_json::to_value(person).unwrap_or_default());
        }
        entry.data = serde_json::to_vec(&v).unwrap_or_default();
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let visits: u64 = args.first().and_then(|a| a.parse().ok()).unwrap_or(20);
    let model_path = args
        .iter()
        .position(|a| a == "--model")
        .and_then(|i| args.get(i + 1));
    let save_path = args
        .iter()
        .position(|a| a == "--save-model")
        .and_then(|i| args.get(i + 1));
    let store = StoreLayout::load(
        concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../configs/stores/store-a.toml"
        )
        .as_ref(),
    )
    .expect("store-a");
    let params = SimParams::default();
    let bytes = match model_path {
        Some(p) => std::fs::read(p).expect("the model file"),
        None => {
            eprintln!("fitting DNN-3-AM on 60 simulated visits ...");
            let train = human_sessions(&store, &params, 60, 5);
            let mut cfg = FitConfig::new(PredictorKind::Dnn3Am);
            cfg.train.max_epochs = 30;
            fit(&train, &cfg, &mut |_| {}).expect("fit").1
        }
    };
    if let Some(p) = save_path {
        std::fs::write(p, &bytes).expect("write the model file");
    }
    let (manifest, rt) = Runtime::load(&bytes).expect("bundle loads");
    let onnx = match &rt.model().core {
        Core::Onnx(b) => Some(b.clone()),
        _ => None,
    };
    let interp = Interpreter::new(&store.catalog);
    let mut crowd = Crowd::new(store.size.width, store.size.depth);
    let mut cal_logs = Vec::new();
    let mut sources = Vec::new();
    let mut shop_seconds = 0.0;
    for i in 0..visits {
        let mut log = sim_log(&store, &params, &interp, 123, i).expect("sim log");
        for e in &mut log.entries {
            if e.topic == "/hri/tracks" {
                crowd.frame(e);
            }
        }
        let (a, b) = (
            log.entries.first().map_or(0, |e| e.log_time),
            log.entries.last().map_or(0, |e| e.log_time),
        );
        shop_seconds += (b - a) as f64 * 1e-9;
        if i < 8 {
            let mut l = SessionLog::default();
            let copy = hri_edge::log::LogContents {
                entries: log.entries.clone(),
                damage: None,
            };
            ReplaySource::new(copy, Pacing::Fast, SourceOptions::default())
                .for_each(|m| l.push(&m));
            cal_logs.push(l);
        }
        sources.push(Source::Replay(ReplaySource::new(
            log,
            Pacing::Fast,
            SourceOptions::default(),
        )));
    }
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let cal = StoreCalibration::fit(&store, &cal_logs, &MotionConfig::default(), &mut rng)
        .expect("calibration");
    let logs_dir = tempfile::tempdir().expect("a temp folder");
    let logs = logs_dir.path().to_owned();
    let agent = Agent::new(
        AgentSetup {
            store: store.clone(),
            robot: "robot-1".into(),
            mode: EdgeMode::Serve,
            brain: BrainConfig::default(),
            calibration: Some(cal),
            log_dir: Some(logs.clone()),
            record_id_seed: None,
        },
        Some((manifest.version.clone(), rt)),
    );
    let rt = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .expect("runtime");
    let (report, wall, cpu) = rt.block_on(async {
        let port = std::net::TcpListener::bind("127.0.0.1:0")
            .and_then(|l| l.local_addr())
            .expect("a free port")
            .port();
        let ep = vec![format!("tcp/127.0.0.1:{port}")];
        let bridge = hri_net::open_peer(&[], &ep).await.expect("bridge session");
        let got = std::sync::Arc::new(std::sync::atomic::AtomicUsize::new(0));
        let g = got.clone();
        let _sub = bridge
            .declare_subscriber("hri/store-a/robot-1/cmd/*")
            .callback(move |_| {
                g.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            })
            .await
            .expect("subscriber");
        let edge = hri_net::open_peer(&ep, &[]).await.expect("edge session");
        tokio::time::sleep(Duration::from_millis(500)).await;
        let (_tx, stop) = tokio::sync::watch::channel(false);
        let cpu0 = cpu_seconds();
        let t0 = Instant::now();
        let report = run(
            agent,
            sources,
            Wiring {
                session: Some(edge),
                keys: Keys::default(),
                outbox: None,
                models_dir: None,
                uplink: Default::default(),
                model_poll: Duration::from_secs(10),
                drain: Duration::ZERO,
                trust: Default::default(),
                bundle_bytes: hri_edge::DEFAULT_MAX_BUNDLE_BYTES,
            },
            stop,
        )
        .await;
        let wall = t0.elapsed().as_secs_f64();
        let cpu = cpu0.zip(cpu_seconds()).map(|(a, b)| b - a);
        tokio::time::sleep(Duration::from_millis(300)).await;
        eprintln!(
            "bridge received {} of {} commands",
            got.load(std::sync::atomic::Ordering::Relaxed),
            report.stats.commands
        );
        (report, wall, cpu)
    });
    let q = |v: &[u32], p: f64| Latencies::quantile(v, p).unwrap_or(0);
    let l = &report.latencies;
    println!("| measure | value |");
    println!("|---|---|");
    println!("| visits, shop time | {visits}, {shop_seconds:.0} s |");
    println!("| tracked people per frame | {} |", EXTRA + 2);
    println!(
        "| messages, decisions, commands | {}, {}, {} |",
        report.stats.messages, report.stats.decisions, report.stats.commands
    );
    println!(
        "| decide latency p50 / p99 | {} / {} µs (n={}) |",
        q(&l.decide_us, 0.5),
        q(&l.decide_us, 0.99),
        l.decide_us.len()
    );
    println!(
        "| command latency p50 / p99 | {} / {} µs (n={}) |",
        q(&l.command_us, 0.5),
        q(&l.command_us, 0.99),
        l.command_us.len()
    );
    println!(
        "| wall time | {wall:.2} s ({:.0}x real time) |",
        shop_seconds / wall
    );
    if let Some(c) = cpu {
        println!(
            "| CPU per shop second at 20 Hz | {:.2} % of a core |",
            100.0 * c / shop_seconds
        );
    }
    if let Some(m) = peak_rss_mb() {
        println!("| peak RSS (incl. fitting) | {m:.0} MB |");
    }
    let Some(onnx) = onnx else {
        println!("(the model is not a network: no tract or onnxruntime figures)");
        return;
    };
    let (m50, m99, mcpu) = model_alone(&onnx, false);
    let (c50, c99, ccpu) = model_alone(&onnx, true);
    let (a50, a99) = (q(&l.decide_us, 0.5), q(&l.decide_us, 0.99));
    println!(
        "| model alone (tract, batch-1 plan, {MODEL_RUNS} runs) p50 / p99, mean CPU | {m50:.1} / {m99:.1} µs, {mcpu:.1} µs |"
    );
    println!(
        "| the same, caches evicted before each of {} runs | {c50:.1} / {c99:.1} µs, {ccpu:.1} µs |",
        MODEL_RUNS / 5
    );
    println!(
        "| agent / model alone | p50 {:.2}x, p99 {:.2}x |",
        f64::from(a50) / m50,
        f64::from(a99) / m99
    );
    let path = std::env::temp_dir().join(format!("hri-agent-bench-{}.onnx", std::process::id()));
    std::fs::write(&path, &onnx).expect("write the ONNX file");
    let script = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../policies/benches/peers/nn_peer.py"
    );
    let peer = Command::new("python3")
        .arg(script)
        .arg("--onnx")
        .arg(&path)
        .args(["--decisions", &MODEL_RUNS.to_string()])
        .args(["--tract-p50-us", &format!("{m50:.1}")])
        .args(["--tract-p99-us", &format!("{m99:.1}")])
        .args(["--agent-p50-us", &a50.to_string()])
        .args(["--agent-p99-us", &a99.to_string()])
        .status();
    match peer {
        Ok(s) if s.success() => {}
        other => println!(
            "onnxruntime peer not run ({other:?}): `pip install onnxruntime`, then run this bench again"
        ),
    }
    let _ = std::fs::remove_file(&path);
}

/// This thread's time on a CPU in µs (Linux; NaN elsewhere).
fn thread_cpu_us() -> f64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next()?.parse::<f64>().ok())
        .map_or(f64::NAN, |ns| ns / 1e3)
}

/// p50 and p99 in microseconds of one decision of the model alone (the
/// batch-1 plan with a random input written into its tensor, as the
/// agent's encoder writes it), and its mean CPU time. `cold`: 64 MB are
/// written before each run, so the weights come from memory as they do
/// in the agent, whose sensor stream and logs pass through the caches
/// between two decisions (a tight loop keeps them cached).
fn model_alone(onnx: &[u8], cold: bool) -> (f64, f64, f64) {
    let p = OnnxPredictor::load(onnx).expect("the bundle's ONNX loads");
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let x: Vec<f32> = (0..p.steps() * p.dim())
        .map(|_| rng.random_range(-1.0..1.0))
        .collect();
    let once = || {
        black_box(
            p.predict_one_with(|input| input.copy_from_slice(black_box(&x)))
                .expect("predict"),
        );
    };
    for _ in 0..100 {
        once();
    }
    let mut junk = if cold {
        vec![0u8; 64 << 20]
    } else {
        Vec::new()
    };
    let mut cpu = 0.0;
    // Evicting costs milliseconds a run: fewer runs.
    let runs = if cold { MODEL_RUNS / 5 } else { MODEL_RUNS };
    let mut times: Vec<f64> = (0..runs)
        .map(|i| {
            junk.iter_mut().step_by(64).for_each(|b| *b = i as u8);
            black_box(&junk);
            let c = thread_cpu_us();
            let t = Instant::now();
            once();
            let wall = t.elapsed().as_secs_f64() * 1e6;
            cpu += thread_cpu_us() - c;
            wall
        })
        .collect();
    times.sort_by(f64::total_cmp);
    let at = |q: f64| times[((times.len() - 1) as f64 * q) as usize];
    (at(0.5), at(0.99), cpu / runs as f64)
}
