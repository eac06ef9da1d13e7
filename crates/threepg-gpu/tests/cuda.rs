//! The generated kernel on an NVIDIA GPU (when this machine has one): every output of every
//! stand within 1e-9 of the CPU's exact path. Without a GPU these tests say so loudly and skip
//! (`THREEPG_REQUIRE_CUDA=1` makes that a failure, as scripts/gpu-check.sh sets it); the clear
//! error of `Device::Cuda` without a driver is checked here too.

use std::io::Write;
use threepg_batch::{Cell, Month};
use threepg_core::{FullOutput, Inputs, RunOptions, Var};
use threepg_gpu::{cuda, Device, GpuError, Kernel, Precision};
use threepg_testkit::{fixtures, shared};

/// Whether CUDA tests must run (and so fail without a GPU).
fn required() -> bool {
    std::env::var("THREEPG_REQUIRE_CUDA").is_ok_and(|v| v == "1")
}

/// `None` (after saying so loudly) when there is no usable GPU.
fn gpu_kernel(inputs: &Inputs<f64>, cells: &[Cell]) -> Option<Kernel> {
    match Kernel::new(inputs, cells, &RunOptions::default(), Device::Cuda, Precision::Double) {
        Ok(k) => Some(k),
        Err(e @ GpuError::NoDevice(_)) if !required() => {
            // straight to the standard error handle, which the test harness does not capture
            let line = format!("*** SKIPPED the CUDA tests: {e} (THREEPG_REQUIRE_CUDA=1 makes this a failure) ***\n");
            let _ = std::io::stderr().write_all(line.as_bytes());
            None
        }
        Err(e) => panic!("{e}"),
    }
}

#[test]
fn without_a_driver_the_cuda_device_is_a_clear_error() {
    let Err(missing) = cuda::libraries() else {
        eprintln!("CUDA libraries present: the error path is not reachable on this machine");
        return;
    };
    let base = fixtures::example();
    let cells = [Cell { species: 0, var: Var::biom_stem, month: Month::Last }];
    let err = Kernel::new(&base, &cells, &RunOptions::default(), Device::Cuda, Precision::Double).unwrap_err();
    assert_eq!(err, missing);
    assert!(matches!(err, GpuError::NoDevice(_)) && err.to_string().starts_with("no CUDA GPU: no "), "{err}");
}

fn close(a: Option<f64>, b: Option<f64>) -> bool {
    match (a, b) {
        (Some(x), Some(y)) => {
            x == y || (x.is_nan() && y.is_nan()) || (x - y).abs() <= 1e-9 * x.abs().max(y.abs()) + 1e-12
        }
        (None, None) => true,
        _ => false,
    }
}

#[test]
fn every_stand_on_the_gpu_is_within_1e9_of_the_cpu() {
    let mut stands = vec![("example".to_string(), fixtures::example())];
    if let Some(dir) = shared::dir() {
        stands.extend(
            shared::cases(&dir)
                .iter()
                .map(|c| (c.file_name().unwrap().to_string_lossy().into(), shared::resolved_inputs(c))),
        );
    }
    for (name, inputs) in stands {
        let mut cells = Vec::new();
        for m in 0..inputs.n_months() {
            for s in 0..inputs.species.len() {
                cells.extend(Var::ALL.iter().map(|&var| Cell { species: s, var, month: Month::Index(m) }));
            }
        }
        let Some(kernel) = gpu_kernel(&inputs, &cells) else { return };
        let out = kernel.run(1, &|_| inputs.clone()).unwrap();
        let mut full = FullOutput::default();
        threepg_core::run(&inputs, &RunOptions::default(), &mut full);
        let bad: Vec<String> = cells
            .iter()
            .enumerate()
            .filter(|(k, c)| !close(out.reduced.get(0, *k), full.get(c.row(), c.species, c.var)))
            .map(|(k, c)| {
                format!(
                    "row {} {:?}: {:?} vs {:?}",
                    c.row(),
                    c.var,
                    out.reduced.get(0, k),
                    full.get(c.row(), c.species, c.var)
                )
            })
            .collect();
        eprintln!("{name} on {}: {} of {} values beyond 1e-9", kernel.device(), bad.len(), cells.len());
        assert!(bad.is_empty(), "{name}: {}", bad[..bad.len().min(5)].join("; "));
    }
}
