//! `seed_noise A.exr B.exr`: the noise of a render from two renders of the same scene with
//! different seeds. Per pixel and RGB channel `e = (a − b)/√2` has the variance of one render's
//! error, so the mean of `|e|` estimates one render's MAE without a reference and the mean of
//! `e²` its mean squared error; also the share of `Σ e²` in the 0.1 % of pixels with the
//! largest `e²` (the fireflies), and the image's mean. Used for the README's equal-time
//! figures where no long reference render exists.

use dusk::film::exr_io::read_exr_channels;
use std::path::Path;
use std::process::ExitCode;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [a, b] = args.as_slice() else {
        eprintln!("usage: seed_noise A.exr B.exr");
        return ExitCode::from(2);
    };
    let rgb = |p: &str| -> Result<Vec<[f64; 3]>, String> {
        let ch = read_exr_channels(Path::new(p), &["R", "G", "B"]).map_err(|e| format!("{p}: {e}"))?;
        Ok((0..ch[0].len()).map(|i| [0, 1, 2].map(|c| ch[c][i] as f64)).collect())
    };
    let (pa, pb) = match (rgb(a), rgb(b)) {
        (Ok(x), Ok(y)) if x.len() == y.len() => (x, y),
        (Ok(_), Ok(_)) => {
            eprintln!("seed_noise: the images differ in size");
            return ExitCode::from(2);
        }
        (Err(e), _) | (_, Err(e)) => {
            eprintln!("seed_noise: {e}");
            return ExitCode::from(2);
        }
    };
    let n = pa.len() as f64;
    let mut e2: Vec<f64> = Vec::with_capacity(pa.len());
    let (mut mae, mut mean) = (0.0, 0.0);
    for (x, y) in pa.iter().zip(&pb) {
        let mut s = 0.0;
        for c in 0..3 {
            let e = (x[c] - y[c]) / 2f64.sqrt();
            mae += e.abs() / 3.0;
            s += e * e / 3.0;
            mean += 0.5 * (x[c] + y[c]) / 3.0;
        }
        e2.push(s);
    }
    let mse: f64 = e2.iter().sum::<f64>() / n;
    e2.sort_by(|p, q| q.total_cmp(p));
    let top = e2.len().div_ceil(1000);
    let share = if mse > 0.0 {
        e2[..top].iter().sum::<f64>() / (mse * n)
    } else {
        0.0
    };
    println!(
        "pixels {} mean {:.4e} mae {:.4e} rmse {:.4e} top-0.1%-share {:.4}",
        pa.len(),
        mean / n,
        mae / n,
        mse.sqrt(),
        share
    );
    ExitCode::SUCCESS
}
