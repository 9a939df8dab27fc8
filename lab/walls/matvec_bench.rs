//! Microbenchmark: one product with a dense order-552 matrix (the size of `A_ww^{-1}` for the
//! default walls) in `f64`, in `f32`, and in `f32` packed symmetric storage (upper rows), compiled
//! for AVX2 + FMA. Standalone (no crate): `rustc -O -C target-cpu=native lab/walls/matvec_bench.rs
//! -o target/matvec_bench && target/matvec_bench`. Output on the project's 2-core machine (idle):
//! dense64 57.4 us, dense32 33.0 us, packed32 32.8 us.
use std::time::Instant;
fn dense64(m:&[f64],n:usize,v:&[f64],out:&mut [f64]){ out.fill(0.0); for (col,&x) in m.chunks_exact(n).zip(v){ for (o,a) in out.iter_mut().zip(col){*o+=a*x;} } }
fn dense32(m:&[f32],n:usize,v:&[f32],out:&mut [f32]){ out.fill(0.0); for (col,&x) in m.chunks_exact(n).zip(v){ for (o,a) in out.iter_mut().zip(col){*o+=a*x;} } }
// packed upper rows: row i holds Z[i][i..n]
fn packed32(p:&[f32],n:usize,v:&[f32],out:&mut [f32]){
  out.fill(0.0); let mut off=0;
  for i in 0..n { let len=n-i; let row=&p[off..off+len]; off+=len;
    let xi=v[i]; let (d, rest)=row.split_first().unwrap();
    let mut acc=[0f32;8]; let vr=&v[i+1..]; let o=&mut out[i+1..];
    let (r8,v8)=(rest.chunks_exact(8), vr.chunks_exact(8));
    let (rr,vrr)=(r8.remainder(),v8.remainder());
    for ((a,b),oo) in r8.zip(v8).zip(o.chunks_exact_mut(8)){ for k in 0..8{acc[k]+=a[k]*b[k]; oo[k]+=a[k]*xi;} }
    let base=o.len()-rr.len();
    let mut t=0f32; for (j,(a,b)) in rr.iter().zip(vrr).enumerate(){ t+=a*b; o[base+j]+=a*xi; }
    out[i]+= d*xi + acc.iter().sum::<f32>() + t;
  }
}
#[target_feature(enable="avx2,fma")] unsafe fn d64a(m:&[f64],n:usize,v:&[f64],o:&mut [f64]){dense64(m,n,v,o)}
#[target_feature(enable="avx2,fma")] unsafe fn d32a(m:&[f32],n:usize,v:&[f32],o:&mut [f32]){dense32(m,n,v,o)}
#[target_feature(enable="avx2,fma")] unsafe fn p32a(m:&[f32],n:usize,v:&[f32],o:&mut [f32]){packed32(m,n,v,o)}
fn main(){
  let n=552; let mut z=vec![0f64;n*n]; for i in 0..n{for j in 0..n{ let x=((i*j+7) as f64*0.37).sin()/(1.0+(i as f64-j as f64).abs()); z[i*n+j]=x; z[j*n+i]=x;}}
  let z32:Vec<f32>=z.iter().map(|&x|x as f32).collect();
  let mut p=vec![]; for i in 0..n{for j in i..n{p.push(z[i*n+j] as f32);}}
  let v:Vec<f64>=(0..n).map(|i|(i as f64*0.1).cos()).collect(); let v32:Vec<f32>=v.iter().map(|&x|x as f32).collect();
  let mut o=vec![0f64;n]; let mut o32=vec![0f32;n]; let mut o32b=vec![0f32;n];
  let reps=20000;
  // touch other memory between to simulate? no
  let t=Instant::now(); for _ in 0..reps{unsafe{d64a(&z,n,&v,&mut o)}} println!("dense64 {:.1} us",t.elapsed().as_secs_f64()*1e6/reps as f64);
  let t=Instant::now(); for _ in 0..reps{unsafe{d32a(&z32,n,&v32,&mut o32)}} println!("dense32 {:.1} us",t.elapsed().as_secs_f64()*1e6/reps as f64);
  let t=Instant::now(); for _ in 0..reps{unsafe{p32a(&p,n,&v32,&mut o32b)}} println!("packed32 {:.1} us",t.elapsed().as_secs_f64()*1e6/reps as f64);
  let e=o.iter().zip(&o32b).map(|(a,b)|(a-*b as f64).abs()).fold(0.0,f64::max); let e2=o.iter().zip(&o32).map(|(a,b)|(a-*b as f64).abs()).fold(0.0,f64::max); println!("err packed {e:e} dense32 {e2:e}");
}
