//! Lane arithmetic: the same kernel runs on one design (`f64`) or on N
//! designs in lockstep (`F<N>`, N f64 lanes that LLVM maps to AVX-512 or
//! AVX2 registers). Only IEEE operations that are correctly rounded per
//! lane are used (+ − × ÷ √ floor, fused multiply–add where written as
//! `mul_add`, compare, select; the compiler never fuses on its own), so a
//! lane computes bit for bit what the scalar kernel computes (the
//! functions built from them: [`crate::simd::maths`]).

#![allow(clippy::needless_range_loop)] // lane loops read best indexed

use std::ops::{Add, Div, Mul, Neg, Sub};

/// A real number, or a pack of lanes of them.
pub trait Real:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    type Mask: Copy;
    fn splat(v: f64) -> Self;
    fn sqrt(self) -> Self;
    fn floor(self) -> Self;
    fn abs(self) -> Self;
    fn select(m: Self::Mask, a: Self, b: Self) -> Self;
    fn lt(self, o: Self) -> Self::Mask;
    fn eq(self, o: Self) -> Self::Mask;
    fn and(a: Self::Mask, b: Self::Mask) -> Self::Mask;
    fn or(a: Self::Mask, b: Self::Mask) -> Self::Mask;
    fn min(self, o: Self) -> Self;
    fn max(self, o: Self) -> Self;
    fn not(m: Self::Mask) -> Self::Mask;
    /// self · a + b with one rounding (IEEE fused multiply–add).
    fn mul_add(self, a: Self, b: Self) -> Self;
    /// Every lane of the mask set / any lane set.
    fn all(m: Self::Mask) -> bool;
    fn any(m: Self::Mask) -> bool;
}

impl Real for f64 {
    type Mask = bool;
    #[inline(always)]
    fn splat(v: f64) -> Self {
        v
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn floor(self) -> Self {
        f64::floor(self)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f64::abs(self)
    }
    #[inline(always)]
    fn select(m: bool, a: f64, b: f64) -> f64 {
        if m {
            a
        } else {
            b
        }
    }
    #[inline(always)]
    fn lt(self, o: f64) -> bool {
        self < o
    }
    #[inline(always)]
    fn eq(self, o: f64) -> bool {
        self == o
    }
    #[inline(always)]
    fn and(a: bool, b: bool) -> bool {
        a & b
    }
    #[inline(always)]
    fn or(a: bool, b: bool) -> bool {
        a | b
    }
    #[inline(always)]
    fn min(self, o: f64) -> f64 {
        if o < self {
            o
        } else {
            self
        }
    }
    #[inline(always)]
    fn max(self, o: f64) -> f64 {
        if o > self {
            o
        } else {
            self
        }
    }
    #[inline(always)]
    fn not(m: bool) -> bool {
        !m
    }
    #[inline(always)]
    fn mul_add(self, a: f64, b: f64) -> f64 {
        f64::mul_add(self, a, b)
    }
    #[inline(always)]
    fn all(m: bool) -> bool {
        m
    }
    #[inline(always)]
    fn any(m: bool) -> bool {
        m
    }
}

/// `build!(zero, M, |i| expr)`: the array `[expr(0), …, expr(M − 1)]`,
/// written out straight for M ≤ 9 (the state's length) once M is known,
/// for the kernels' arrays of vectors. Not `std::array::from_fn`, nor a
/// function taking a closure: LLVM may leave the function or the closure
/// out of line (it did once a kernel instance had several callers), and
/// out of line they are compiled without the kernel's target features
/// (`mul_add` a call of software fma, 2.5× slower); not a loop: LLVM
/// vectorises a loop over an array of vectors across its components, with
/// gathers and scatters (as slow).
macro_rules! build {
    ($zero:expr, $m:expr, |$i:ident| $e:expr) => {{
        let mut out = [$zero; $m];
        $crate::simd::lanes::build!(@at out, $m, $i, $e; 0 1 2 3 4 5 6 7 8);
        #[allow(clippy::reversed_empty_ranges)]
        for $i in 9..$m {
            out[$i] = $e;
        }
        out
    }};
    (@at $out:ident, $m:expr, $i:ident, $e:expr; $($k:literal)*) => {
        $(
            #[allow(clippy::absurd_extreme_comparisons)]
            if $k < $m {
                let $i: usize = $k;
                $out[$k] = $e;
            }
        )*
    };
}
pub(crate) use build;

/// A mask over N lanes, each lane all ones (set) or all zeros (clear): the
/// form a vector compare gives, so that mask logic and selects stay in
/// vector registers (a `[bool; N]` is packed to bytes and widened back).
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(align(64))]
pub struct Mask<const N: usize>([u64; N]);

impl<const N: usize> Mask<N> {
    /// Lane i set where `f(i)`.
    #[inline(always)]
    pub fn from_fn(f: impl Fn(usize) -> bool) -> Self {
        Mask(std::array::from_fn(|i| lane_mask(f(i))))
    }
    /// Whether lane i is set.
    #[inline(always)]
    pub fn get(&self, i: usize) -> bool {
        self.0[i] != 0
    }
    /// Set or clear lane i.
    #[inline(always)]
    pub fn set(&mut self, i: usize, v: bool) {
        self.0[i] = lane_mask(v);
    }
}

/// All ones for true, all zeros for false.
#[inline(always)]
fn lane_mask(b: bool) -> u64 {
    (b as u64).wrapping_neg()
}

/// N f64 lanes.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(align(64))]
pub struct F<const N: usize>(pub [f64; N]);

macro_rules! lanewise {
    ($tr:ident, $f:ident, $op:tt) => {
        impl<const N: usize> $tr for F<N> {
            type Output = Self;
            #[inline(always)]
            fn $f(self, o: Self) -> Self {
                let mut r = [0.0; N];
                for i in 0..N {
                    r[i] = self.0[i] $op o.0[i];
                }
                F(r)
            }
        }
    };
}
lanewise!(Add, add, +);
lanewise!(Sub, sub, -);
lanewise!(Mul, mul, *);
lanewise!(Div, div, /);

impl<const N: usize> Neg for F<N> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        let mut r = [0.0; N];
        for i in 0..N {
            r[i] = -self.0[i];
        }
        F(r)
    }
}

impl<const N: usize> F<N> {
    #[inline(always)]
    fn map(self, f: impl Fn(f64) -> f64) -> Self {
        let mut r = [0.0; N];
        for i in 0..N {
            r[i] = f(self.0[i]);
        }
        F(r)
    }
}

impl<const N: usize> Real for F<N> {
    type Mask = Mask<N>;
    #[inline(always)]
    fn splat(v: f64) -> Self {
        F([v; N])
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        self.map(f64::sqrt)
    }
    #[inline(always)]
    fn floor(self) -> Self {
        self.map(f64::floor)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        self.map(f64::abs)
    }
    #[inline(always)]
    fn select(m: Mask<N>, a: Self, b: Self) -> Self {
        let mut r = [0.0; N];
        for i in 0..N {
            r[i] = if m.0[i] != 0 { a.0[i] } else { b.0[i] };
        }
        F(r)
    }
    #[inline(always)]
    fn lt(self, o: Self) -> Mask<N> {
        let mut r = [0; N];
        for i in 0..N {
            r[i] = lane_mask(self.0[i] < o.0[i]);
        }
        Mask(r)
    }
    #[inline(always)]
    fn eq(self, o: Self) -> Mask<N> {
        let mut r = [0; N];
        for i in 0..N {
            r[i] = lane_mask(self.0[i] == o.0[i]);
        }
        Mask(r)
    }
    #[inline(always)]
    fn and(a: Mask<N>, b: Mask<N>) -> Mask<N> {
        let mut r = [0; N];
        for i in 0..N {
            r[i] = a.0[i] & b.0[i];
        }
        Mask(r)
    }
    #[inline(always)]
    fn or(a: Mask<N>, b: Mask<N>) -> Mask<N> {
        let mut r = [0; N];
        for i in 0..N {
            r[i] = a.0[i] | b.0[i];
        }
        Mask(r)
    }
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        let mut r = [0.0; N];
        for i in 0..N {
            r[i] = if o.0[i] < self.0[i] {
                o.0[i]
            } else {
                self.0[i]
            };
        }
        F(r)
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        let mut r = [0.0; N];
        for i in 0..N {
            r[i] = if o.0[i] > self.0[i] {
                o.0[i]
            } else {
                self.0[i]
            };
        }
        F(r)
    }
    #[inline(always)]
    fn mul_add(self, a: Self, b: Self) -> Self {
        let mut r = [0.0; N];
        for i in 0..N {
            r[i] = f64::mul_add(self.0[i], a.0[i], b.0[i]);
        }
        F(r)
    }
    #[inline(always)]
    fn not(m: Mask<N>) -> Mask<N> {
        let mut r = [0; N];
        for i in 0..N {
            r[i] = !m.0[i];
        }
        Mask(r)
    }
    #[inline(always)]
    fn all(m: Mask<N>) -> bool {
        m.0.iter().fold(!0, |a, &b| a & b) != 0
    }
    #[inline(always)]
    fn any(m: Mask<N>) -> bool {
        m.0.iter().fold(0, |a, &b| a | b) != 0
    }
}
