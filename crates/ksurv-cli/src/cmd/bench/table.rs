//! Table I of `bench paper` as Markdown (`table1.md`, with the paper's own figures beside
//! ksurv's for k = 1) and as CSV (`table1.csv`), from the library's [`Summary`] rows.

use ksurv::experiment::{self, Summary};
use ksurv::plan::improve::Mode;
use std::fmt::Write as _;

/// The paper's Table I (k = 1, Java, 2010 laptop): milliseconds of generation, selection,
/// replacement, improvement and total, for the first 11 of [`rows`](experiment::rows) in the same order.
const PAPER_TABLE1: [[f64; 5]; 11] = [
    [37.3, 0.0, 2124.3, 17360.9, 19533.3],
    [31.0, 2894.6, 1577.1, 17329.0, 21841.0],
    [29.3, 2505.0, 1788.5, 16791.9, 21125.8],
    [28.6, 2649.5, 1854.2, 16441.6, 20986.7],
    [27.2, 48686.9, 1613.3, 18391.3, 68733.7],
    [430.0, 0.0, 2475.7, 15752.9, 18676.3],
    [381.9, 4344.8, 3300.1, 18795.2, 26841.3],
    [384.7, 3550.3, 3017.6, 17998.5, 24972.5],
    [379.9, 4112.4, 2673.5, 18782.7, 25970.8],
    [380.0, 56769.0, 1991.2, 15978.2, 75144.8],
    [375.3, 0.0, 2968.9, 18934.4, 22305.3],
];

/// The CSV header of [`table_csv`].
const CSV_HEADER: &str = "k,method,generator,selector,mode,ours,reps,generation_ms,selection_ms,replacement_ms,improvement_ms,total_ms,survive_selection,survive_replacement,survive_improvement";

/// `table1.csv`: a header and one line per (k, row).
///
pub(super) fn table_csv(summaries: &[Summary]) -> String {
    let rows = experiment::rows();
    let mut s = String::from(CSV_HEADER);
    s.push('\n');
    for x in summaries {
        let r = rows[x.row];
        let mode = match r.mode {
            Mode::Paper => "paper",
            Mode::Joint => "joint",
        };
        let _ = write!(
            s,
            "{},{},{},{},{},{},{}",
            x.k,
            r.name(),
            r.generator.name(),
            r.selector.name(),
            mode,
            r.ours,
            x.reps
        );
        for v in x.ms {
            let _ = write!(s, ",{v:.3}");
        }
        for v in x.survive {
            let _ = write!(s, ",{v:.6}");
        }
        s.push('\n');
    }
    s
}

/// `table1.md`: per k, mean milliseconds per phase and mean `Survive_k` after each phase; for
/// k = 1 the paper's Table I beside ours. `header` is printed first (command, machine, …).
pub(super) fn table_md(summaries: &[Summary], header: &str) -> String {
    let rows = experiment::rows();
    let mut s = String::from(header);
    if !s.is_empty() && !s.ends_with("\n\n") {
        s.push_str(if s.ends_with('\n') { "\n" } else { "\n\n" });
    }
    for &k in &experiment::KS {
        let xs: Vec<&Summary> = summaries.iter().filter(|x| x.k == k).collect();
        if xs.is_empty() {
            continue;
        }
        let _ = writeln!(s, "### k = {k}\n");
        if k == 1 {
            s.push_str("| method | gen ms | sel ms | rep ms | imp ms | total ms | paper gen | paper sel | paper rep | paper imp | paper total | S sel | S rep | S imp |\n");
            s.push_str("|---|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|\n");
        } else {
            s.push_str("| method | gen ms | sel ms | rep ms | imp ms | total ms | S sel | S rep | S imp |\n");
            s.push_str("|---|--:|--:|--:|--:|--:|--:|--:|--:|\n");
        }
        for x in xs {
            let r = rows[x.row];
            let name = if r.ours {
                format!("**{}**", r.name())
            } else {
                r.name()
            };
            let _ = write!(s, "| {name} |");
            for v in x.ms {
                let _ = write!(s, " {v:.1} |");
            }
            if k == 1 {
                match PAPER_TABLE1.get(x.row).filter(|_| !r.ours) {
                    Some(p) => p.iter().for_each(|v| {
                        let _ = write!(s, " {v:.1} |");
                    }),
                    None => s.push_str(" – | – | – | – | – |"),
                }
            }
            for v in x.survive {
                let _ = write!(s, " {v:.4} |");
            }
            s.push('\n');
        }
        s.push('\n');
    }
    s.push_str("gen/sel/rep/imp: mean wall-clock ms of generation, selection, replacement and improvement (shortening with escapes); S sel/rep/imp: mean Survive_k after selection, replacement and improvement. \"paper\": Table I of the paper (Java, 2010 MacBook Pro, k = 1 only).\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use ksurv::experiment::{run, summarise, Setup};

    #[test]
    fn one_line_per_k_and_row() {
        let s = summarise(
            &run(
                &Setup {
                    reps: 1,
                    seed: 1,
                    candidates: 4,
                },
                &|_, _| {},
            )
            .unwrap(),
        );
        assert_eq!(table_csv(&s).lines().count(), 1 + 48);
        let md = table_md(&s, "# run");
        assert!(md.starts_with("# run\n\n### k = 1\n"), "{md}");
        assert_eq!(md.matches("### k = ").count(), 4);
    }
}
