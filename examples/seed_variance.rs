//! `seed_variance A.exr B.exr C.exr …`: the true noise of a render from several renders of the
//! same scene with different seeds. Per pixel and RGB channel the sample variance of the renders'
//! values over seeds is the variance of one render's pixel mean, whatever the pixel sampler (the
//! renders' own `stderr` channels assume independent samples, which overstates a Sobol render's
//! noise). Prints the mean of that variance, the mean of the renders' own `stderr²` (the
//! estimate a single render gives) and the firefly share, the share of the summed variance in
//! the 0.1 % brightest pixels (by the seeds' mean luminance) as `dusk compare` defines it,
//! computed both ways, and the true variance of a pixel among the brightest 0.1 % and among the
//! rest, the same relative to the pixels' squared means, and the share an image of this
//! brightness with the same relative noise in every pixel would have; then each render's own
//! firefly share (its own brightest pixels, its own `stderr`, as
//! `dusk compare` computes it). Used for the README's fig8 firefly figures.
//!
//! ```text
//! dusk render scenes/fig8.toml --width 128 --height 64 --spp 90 --seed 1 --out g1   # … seeds 1–8
//! cargo run --release --example seed_variance -- g1.exr g2.exr … g8.exr
//! ```

use dusk::film::exr_io::read_exr_channels;
use dusk::film::tonemap::luminance;
use std::path::Path;
use std::process::ExitCode;

struct Image {
    rgb: Vec<[f64; 3]>,
    var: Vec<f64>,
}

fn read(p: &str) -> Result<Image, String> {
    let names = ["R", "G", "B", "stderr.R", "stderr.G", "stderr.B"];
    let ch = read_exr_channels(Path::new(p), &names).map_err(|e| format!("{p}: {e}"))?;
    let sq = |x: f32| (x as f64) * (x as f64);
    Ok(Image {
        rgb: (0..ch[0].len()).map(|i| [0, 1, 2].map(|c| ch[c][i] as f64)).collect(),
        var: (0..ch[0].len())
            .map(|i| (3..6).map(|c| sq(ch[c][i])).sum::<f64>() / 3.0)
            .collect(),
    })
}

fn share(var: &[f64], order: &[usize]) -> f64 {
    let k = var.len().div_ceil(1000);
    order[..k].iter().map(|&i| var[i]).sum::<f64>() / var.iter().sum::<f64>()
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.len() < 3 {
        eprintln!("usage: seed_variance A.exr B.exr C.exr [...]");
        return ExitCode::from(2);
    }
    let images: Vec<Image> = match args.iter().map(|p| read(p)).collect::<Result<_, _>>() {
        Ok(v) => v,
        Err(e) => {
            eprintln!("seed_variance: {e}");
            return ExitCode::from(2);
        }
    };
    let len = images[0].rgb.len();
    if images.iter().any(|im| im.rgb.len() != len) {
        eprintln!("seed_variance: the images differ in size");
        return ExitCode::from(2);
    }
    let k = images.len() as f64;
    let mut mean = vec![[0.0; 3]; len];
    for im in &images {
        for (m, p) in mean.iter_mut().zip(&im.rgb) {
            for c in 0..3 {
                m[c] += p[c] / k;
            }
        }
    }
    let true_var: Vec<f64> = (0..len)
        .map(|i| {
            let s: f64 = images
                .iter()
                .map(|im| (0..3).map(|c| (im.rgb[i][c] - mean[i][c]).powi(2)).sum::<f64>())
                .sum();
            s / (k - 1.0) / 3.0
        })
        .collect();
    let own_var: Vec<f64> = (0..len)
        .map(|i| images.iter().map(|im| im.var[i]).sum::<f64>() / k)
        .collect();
    let brightest_first = |rgb: &[[f64; 3]]| {
        let mut order: Vec<usize> = (0..len).collect();
        order.sort_by(|&a, &b| luminance(rgb[b]).total_cmp(&luminance(rgb[a])));
        order
    };
    let order = brightest_first(&mean);
    let avg = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    println!(
        "{} renders: mean variance over seeds {:.4e}, mean own stderr² {:.4e} (ratio {:.3}); firefly share over seeds {:.4}, from own stderr {:.4}",
        images.len(),
        avg(&true_var),
        avg(&own_var),
        avg(&own_var) / avg(&true_var),
        share(&true_var, &order),
        share(&own_var, &order)
    );
    let k = len.div_ceil(1000);
    let top = order[..k].iter().map(|&i| true_var[i]).sum::<f64>() / k as f64;
    let rest = order[k..].iter().map(|&i| true_var[i]).sum::<f64>() / (len - k) as f64;
    println!("  variance over seeds: the brightest 0.1 % {top:.4e} a pixel, the rest {rest:.4e} a pixel");
    // The same in relative terms (variance over the seeds' mean squared), and the share an
    // image with this brightness and the same relative noise in every pixel would have: the
    // brightest pixels' share of the summed squared means.
    let sq: Vec<f64> = mean
        .iter()
        .map(|m| m.iter().map(|c| c * c).sum::<f64>() / 3.0)
        .collect();
    let rel: Vec<f64> = (0..len).map(|i| true_var[i] / sq[i].max(1e-300)).collect();
    let mut rest_rel: Vec<f64> = order[k..].iter().map(|&i| rel[i]).collect();
    rest_rel.sort_by(f64::total_cmp);
    println!(
        "  relative variance over seeds: the brightest 0.1 % {:.4e} a pixel, the rest {:.4e} (median {:.4e}); \
         the share of even relative noise {:.4}",
        order[..k].iter().map(|&i| rel[i]).sum::<f64>() / k as f64,
        avg(&rest_rel),
        rest_rel[rest_rel.len() / 2],
        share(&sq, &order)
    );
    let own: Vec<String> = images
        .iter()
        .map(|im| format!("{:.4}", share(&im.var, &brightest_first(&im.rgb))))
        .collect();
    println!(
        "  each render's own firefly share (as dusk compare computes it): {}",
        own.join(", ")
    );
    ExitCode::SUCCESS
}
