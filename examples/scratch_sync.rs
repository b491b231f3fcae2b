use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;
fn work(x: &mut [f64]) {
    for v in x.iter_mut() {
        *v = *v * 0.999_999 + 1e-7;
    }
}
fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .map(|s| s.parse().unwrap())
        .unwrap_or(4000);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    let mut data = vec![1.0f64; 2 * n];
    let reps = 20000;
    for round in 0..3 {
        // rayon: one join per step
        let t = pool.install(|| {
            let t = Instant::now();
            for _ in 0..reps {
                let (a, b) = data.split_at_mut(n);
                rayon::join(|| work(a), || work(b));
            }
            t.elapsed().as_secs_f64() / reps as f64 * 1e6
        });
        // serial reference: both halves on one thread
        let t0 = Instant::now();
        for _ in 0..reps {
            work(&mut data);
        }
        let ts = t0.elapsed().as_secs_f64() / reps as f64 * 1e6;
        // spin barrier with std threads (persistent)
        let gen = AtomicU64::new(0);
        let done = AtomicU64::new(0);
        let (a, b) = data.split_at_mut(n);
        let tb = std::thread::scope(|s| {
            s.spawn(|| {
                for k in 1..=reps as u64 {
                    while gen.load(Ordering::Acquire) < k {
                        std::hint::spin_loop();
                    }
                    work(b);
                    done.store(k, Ordering::Release);
                }
            });
            let t = Instant::now();
            for k in 1..=reps as u64 {
                gen.store(k, Ordering::Release);
                work(a);
                while done.load(Ordering::Acquire) < k {
                    std::hint::spin_loop();
                }
            }
            t.elapsed().as_secs_f64() / reps as f64 * 1e6
        });
        println!("round {round}: n={n} serial {ts:.2} us, rayon join {t:.2} us, spin {tb:.2} us");
    }
}
