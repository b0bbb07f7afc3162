//! The instruction set the batch kernels run on: AVX-512, AVX2 or the
//! portable fallback, detected once per process from the CPU, or forced
//! narrower by `ISLIDER_KERNEL` (for benchmarks and the kernels' tests).

/// An instruction set the kernels are compiled for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Isa {
    /// AVX-512 (F, DQ, VL) with FMA.
    Avx512,
    /// AVX2 with FMA.
    Avx2,
    /// No wide registers assumed.
    Portable,
}

impl Isa {
    /// Every instruction set, widest first.
    pub const ALL: [Isa; 3] = [Isa::Avx512, Isa::Avx2, Isa::Portable];

    /// Its name, as `ISLIDER_KERNEL` and the binding (`_core.KERNEL`) give it.
    pub const fn name(self) -> &'static str {
        match self {
            Isa::Avx512 => "avx512",
            Isa::Avx2 => "avx2",
            Isa::Portable => "portable",
        }
    }

    /// Designs per lockstep group on it: two registers' worth of f64
    /// lanes (see `batch::lockstep`), 4 for the portable kernel.
    pub const fn lanes(self) -> usize {
        match self {
            Isa::Avx512 => 16,
            Isa::Avx2 => 8,
            Isa::Portable => 4,
        }
    }

    /// The instruction set called `name`, if one is.
    pub fn parse(name: &str) -> Option<Isa> {
        Isa::ALL.into_iter().find(|isa| isa.name() == name)
    }

    /// Whether this machine's CPU runs it.
    pub fn supported(self) -> bool {
        match self {
            Isa::Avx512 => detect_avx512(),
            Isa::Avx2 => detect_avx2(),
            Isa::Portable => true,
        }
    }

    /// The instruction set this process runs: the widest this CPU has,
    /// unless `ISLIDER_KERNEL=portable` or `avx2` forces a narrower one.
    /// Chosen once per process.
    pub fn current() -> Isa {
        static CURRENT: std::sync::OnceLock<Isa> = std::sync::OnceLock::new();
        *CURRENT.get_or_init(choose)
    }
}

fn choose() -> Isa {
    if let Ok(v) = std::env::var("ISLIDER_KERNEL") {
        match Isa::parse(&v) {
            Some(Isa::Portable) => return Isa::Portable,
            Some(Isa::Avx2) if detect_avx2() => return Isa::Avx2,
            _ => {}
        }
    }
    if detect_avx512() {
        Isa::Avx512
    } else if detect_avx2() {
        Isa::Avx2
    } else {
        Isa::Portable
    }
}

fn detect_avx512() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        is_x86_feature_detected!("avx512f")
            && is_x86_feature_detected!("fma")
            && is_x86_feature_detected!("avx512dq")
            && is_x86_feature_detected!("avx512vl")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

fn detect_avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        is_x86_feature_detected!("avx2") && is_x86_feature_detected!("fma")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// Why `ISLIDER_KERNEL` cannot be honoured, if it is set to a kernel this
/// machine does not run (an unknown name, or avx2 without the CPU for it):
/// the binding refuses it at import rather than run another kernel silently.
pub fn request_error() -> Option<String> {
    let v = std::env::var("ISLIDER_KERNEL").ok()?;
    if v == "default" || v.is_empty() {
        return None;
    }
    match Isa::parse(&v) {
        Some(isa) if isa.supported() => None,
        Some(_) => Some(format!(
            "ISLIDER_KERNEL={v}: this CPU cannot run that kernel"
        )),
        None => Some(format!(
            "ISLIDER_KERNEL={v:?} is not a kernel: give portable, avx2, avx512 or default (the \
             best this machine runs)"
        )),
    }
}
