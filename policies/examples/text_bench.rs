//! Times the speech pipeline on synthetic clerk utterances and writes them
//! (with their stems) for the scikit-learn / scipy peer,
//! `policies/benches/peers/text_peer.py`, to run on the same data.
//!
//! cargo run -p hri-policies --example text_bench -- N DIMS OUT_DIR [MAX_LEAVES]
//! One size per process, so the reported peak RSS belongs to that size.
//! `MAX_LEAVES` (default the clustering's, 4000) below its default runs
//! the chunked clustering of a fleet's 200,000 utterances at a size that
//! takes a minute: chunks start above four times it distinct texts.

use std::io::Write;
use std::time::Instant;

use hri_policies::text::stems;
use hri_policies::text::synth::{SynthConfig, clerk_utterances};
use hri_policies::text::{
    ClusterConfig, Dim, KeywordConfig, KeywordModel, TextConfig, TextModel, cluster_utterances,
    typical_agreement,
};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn peak_rss_mb() -> f64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    status
        .lines()
        .find(|l| l.starts_with("VmHWM:"))
        .and_then(|l| l.split_whitespace().nth(1))
        .and_then(|kb| kb.parse::<f64>().ok())
        .map_or(f64::NAN, |kb| kb / 1024.0)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let n: usize = args.get(1).map_or(Ok(2000), |s| s.parse())?;
    let dims: usize = args.get(2).map_or(Ok(300), |s| s.parse())?;
    let out = std::path::PathBuf::from(args.get(3).map_or("/tmp/text_bench", String::as_str));
    std::fs::create_dir_all(&out)?;
    let mut ccfg = ClusterConfig::default();
    if let Some(m) = args.get(4) {
        ccfg.max_leaves = m.parse()?;
    }

    let data = clerk_utterances(
        n,
        &SynthConfig::default(),
        &mut ChaCha8Rng::seed_from_u64(42),
    );
    let texts: Vec<&str> = data.iter().map(|u| u.text.as_str()).collect();
    let mut f = std::io::BufWriter::new(std::fs::File::create(out.join(format!("utt_{n}.tsv")))?);
    for u in &data {
        writeln!(f, "{}\t{}\t{}", u.meaning, u.text, stems(&u.text).join(" "))?;
    }
    f.flush()?;

    let cfg = TextConfig {
        dim: Dim::Fixed(dims),
        ..TextConfig::default()
    };
    let t = Instant::now();
    let lsa = TextModel::fit(&texts, &cfg, &mut ChaCha8Rng::seed_from_u64(1))?;
    let t_fit = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let mut vectors: Vec<Vec<f32>> = texts.iter().map(|s| lsa.embed(s)).collect();
    let t_embed = t.elapsed().as_secs_f64();
    let mut sv = std::fs::File::create(out.join(format!("ours_sv_{n}.txt")))?;
    for s in lsa.singular_values() {
        writeln!(sv, "{s}")?;
    }
    let rss_lsa = peak_rss_mb();

    let kcfg = KeywordConfig::default();
    let t = Instant::now();
    let kw = KeywordModel::fit(&texts, &kcfg, &mut ChaCha8Rng::seed_from_u64(2))?;
    for (v, s) in vectors.iter_mut().zip(&texts) {
        v.extend(kw.vector(s));
    }
    let t_kw = t.elapsed().as_secs_f64();

    let t = Instant::now();
    let c = cluster_utterances(&texts, &vectors, &ccfg, &mut ChaCha8Rng::seed_from_u64(3))?;
    let t_cluster = t.elapsed().as_secs_f64();
    let labels: Vec<u32> = data.iter().map(|u| u.meaning).collect();
    let r = typical_agreement(&c, &labels)?;
    // One line per cluster, for looking at the ones whose typical disagrees.
    let mut cf = std::io::BufWriter::new(std::fs::File::create(
        out.join(format!("clusters_{n}.tsv")),
    )?);
    for cl in &c.clusters {
        let mut counts = std::collections::HashMap::new();
        for &m in &cl.members {
            *counts.entry(labels[m]).or_insert(0usize) += 1;
        }
        let (top, top_n) = counts
            .iter()
            .max_by_key(|(l, k)| (**k, std::cmp::Reverse(**l)))
            .map_or((0, 0), |(l, k)| (*l, *k));
        writeln!(
            cf,
            "{}\t{}\t{:.3}\t{}\t{}\t{}\t{}\t{}",
            cl.members.len(),
            cl.speakable,
            cl.coherence,
            labels[cl.typical],
            top,
            top_n,
            counts.len(),
            texts[cl.typical]
        )?;
    }
    cf.flush()?;

    println!(
        "| n | vocab | lsa dim | kw dim | fit LSA s | embed s | keywords s | cluster s | leaves | approx | clusters | speakable | typical agrees | speakable agrees | purity | peak RSS after LSA MB | peak RSS MB |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    println!(
        "| {n} | {} | {} | {} | {t_fit:.2} | {t_embed:.2} | {t_kw:.2} | {t_cluster:.2} | {} | {} | {} | {} | {:.3} | {:.3} | {:.3} | {rss_lsa:.0} | {:.0} |",
        lsa.vocabulary_len(),
        lsa.dim(),
        kw.dim(),
        c.leaves,
        c.approximate,
        r.clusters,
        r.speakable,
        r.share,
        r.speakable_share,
        r.purity,
        peak_rss_mb()
    );
    Ok(())
}
