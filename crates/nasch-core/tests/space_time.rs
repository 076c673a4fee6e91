//! Space–time windows: every vehicle is drawn once per row, each one where its recorded move
//! took it, the same params give the same window, and a bad window is an error.

use nasch_core::{space_time, Initial, Model, RunParams, SpaceTime};

fn params(model: Model, length: u64, vehicles: u64) -> RunParams {
    RunParams {
        model,
        length,
        vehicles,
        warmup: 500,
        steps: 10,
        sample_every: 10,
        seed: 5,
        stream: 3,
        detectors: None,
        initial: Initial::Random,
        boundary: nasch_core::Boundary::Ring,
        zones: Vec::new(),
        observe: Default::default(),
    }
}

#[test]
fn vehicles_are_conserved_and_move_by_their_speed() {
    for model in [
        Model::Nasch { vmax: 5, p: 0.5 },
        Model::Nasch { vmax: 1, p: 0.25 },
    ] {
        let w = space_time(&params(model, 300, 60), 0, 300, 200).unwrap();
        for t in 0..w.steps {
            let row = w.row(t);
            assert_eq!(row.iter().filter(|&&c| c != SpaceTime::EMPTY).count(), 60);
            if t == 0 {
                continue;
            }
            let prev = w.row(t - 1);
            for (x, &v) in row.iter().enumerate() {
                if v == SpaceTime::EMPTY {
                    continue;
                }
                let from = (x + 300 - v as usize) % 300;
                assert_ne!(
                    prev[from],
                    SpaceTime::EMPTY,
                    "{model:?}: t = {t}, x = {x}, v = {v}"
                );
            }
        }
        assert_eq!(w, space_time(&params(model, 300, 60), 0, 300, 200).unwrap());
    }
    // The ASEP: 0/1 speeds, conserved vehicles.
    let w = space_time(&params(Model::Asep, 100, 30), 10, 50, 20).unwrap();
    assert!(w.cells.iter().all(|&c| c <= 1 || c == SpaceTime::EMPTY));
}

#[test]
fn a_window_larger_than_the_ring_or_memory_is_refused() {
    let p = params(Model::Nasch { vmax: 5, p: 0.5 }, 1000, 100);
    for (first, sites, steps, why) in [
        (0, 1001, 10, "larger than the ring"),
        (900, 200, 10, "larger than the ring"),
        (0, 0, 10, "at least one site"),
        (0, 1000, 1 << 20, "bytes"),
    ] {
        let e = space_time(&p, first, sites, steps).unwrap_err();
        assert_eq!(e.field, "space_time");
        assert!(e.message.contains(why), "{e}");
    }
}
