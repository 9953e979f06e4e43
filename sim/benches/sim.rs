//! Simulated sessions per second: records only, and with MCAP sensor logs.

// criterion_group! defines a public function it cannot document.
#![allow(missing_docs)]

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use hri_shared::config::StoreLayout;
use hri_sim::human_session;
use hri_sim::write_mcap;
use hri_sim::{Interpreter, SimParams};

fn bench(c: &mut Criterion) {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../configs/stores/store-a.toml");
    let store = StoreLayout::load(&p).expect("store layout");
    let params = SimParams::default();
    let interp = Interpreter::new(&store.catalog);
    let mut g = c.benchmark_group("sim");
    g.throughput(Throughput::Elements(1));
    let mut i = 0u64;
    g.bench_function("session_records", |b| {
        b.iter(|| {
            i += 1;
            let o = human_session(&store, &params, &interp, 1, i, false);
            black_box(hri_shared::record::write_session(&o.session))
        })
    });
    g.bench_function("session_records_and_mcap", |b| {
        b.iter(|| {
            i += 1;
            let o = human_session(&store, &params, &interp, 1, i, true);
            let mut buf = std::io::Cursor::new(Vec::new());
            if let Some(log) = &o.log {
                write_mcap(log, &params.tracker, &mut buf).expect("mcap");
            }
            black_box((
                hri_shared::record::write_session(&o.session),
                buf.into_inner().len(),
            ))
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
