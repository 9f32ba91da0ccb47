// Design experiment for issue #6 (not part of the library, the build or the tests): does a
// cluster-pair layout speed up the SPH pair pass?  The same pair terms as the solver's fused solid
// pass (continuity, velocity gradient, momentum with Monaghan AV, energy; one body, no artificial
// stress; 3D Wendland C2, h = 1.2 dx, the 27,000-particle lattice of benchmarks/sph_throughput.py)
// are evaluated twice:
//   ref  - the solver's present form: half Verlet list, scalar, the j terms scattered per pair;
//   cp   - particles sorted into clusters of 4 (2 x 2 x 1 lattice cells), a half list of cluster
//          pairs, each i against the 4 j of a cluster as one 4-lane vector (GCC vector extensions:
//          AVX2 where compiled for it, two SSE halves otherwise, same lanes and the same bits),
//          j terms added to contiguous sorted arrays, with the per-step gather into sorted copies.
// It checks that both give the same sums (to rounding; exit status 2 if not) and prints the
// timings (median of 7) as one JSON line. Built and run by benchmarks/cluster_pair.py.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <random>
#include <vector>
#include <numeric>
#ifndef CW0
#define CW0 2.0
#define CW1 2.0
#define CW2 1.0
#endif
typedef double v4 __attribute__((vector_size(32)));
static constexpr int KC = 16;  // acc3 de eav drho mu L9
static const double SIG = 21.0 / (16.0 * M_PI);
struct P {
  int n; std::vector<double> x, v, vol, m, rho, cs, A, h;
};
static inline void kern(double q, double& f, double& dfq) { double t = 1 - 0.5 * q; double t3 = t * t * t; f = t3 * t * (2 * q + 1); dfq = -5 * t3; }

// ---- reference: half list, scalar, per pair as in the solver
void ref_pass(const P& p, const std::vector<int64_t>& off, const std::vector<int32_t>& nb, std::vector<double>& C) {
  std::fill(C.begin(), C.end(), 0.0);
  const double al = 1, be = 2, e2 = 0.01;
  for (int i = 0; i < p.n; ++i) {
    double acc[3] = {0,0,0}, de = 0, eav = 0, drho = 0, mm = 0, L[9] = {};
    const double* xi = &p.x[3*i]; const double* vi = &p.v[3*i];
    for (int64_t q = off[i]; q < off[i+1]; ++q) {
      int j = nb[q];
      double dx[3]; for (int d = 0; d < 3; ++d) dx[d] = xi[d] - p.x[3*j+d];
      double r2 = dx[0]*dx[0]+dx[1]*dx[1]+dx[2]*dx[2], hij = 0.5*(p.h[i]+p.h[j]);
      if (r2 >= 4*hij*hij) continue;
      double ih = 1/hij, r = std::sqrt(r2), f, dfq; kern(r*ih, f, dfq);
      double dwr = SIG*ih*ih*ih*ih*ih*dfq;
      double g[3], vij[3]; for (int d = 0; d < 3; ++d) { g[d] = dx[d]*dwr; vij[d] = vi[d]-p.v[3*j+d]; }
      double vg = vij[0]*g[0]+vij[1]*g[1]+vij[2]*g[2];
      double* Cj = &C[(size_t)j*KC];
      double Vj = p.vol[j], Vi = p.vol[i];
      drho += Vj*vg; Cj[5] += Vi*vg;
      for (int a = 0; a < 3; ++a) for (int b = 0; b < 3; ++b) { double o = vij[a]*g[b]; L[a*3+b] -= o*Vj; Cj[7+a*3+b] -= o*Vi; }
      double vx = vij[0]*dx[0]+vij[1]*dx[1]+vij[2]*dx[2];
      bool ap = vx < 0; double mu = ap ? hij*vx/(r2+e2*hij*hij) : 0;
      double cij = 0.5*(p.cs[i]+p.cs[j]), rij = 0.5*(p.rho[i]+p.rho[j]);
      double Pi = ap ? (-al*cij*mu+be*mu*mu)/rij : 0;
      mm = std::max(mm, -mu); Cj[6] = std::max(Cj[6], -mu);
      double Tg[3]; for (int a = 0; a < 3; ++a) { double s = 0; for (int b = 0; b < 3; ++b) s += (p.A[9*i+3*a+b]+p.A[9*j+3*a+b])*g[b]; Tg[a] = s; }
      double w = 0; for (int d = 0; d < 3; ++d) { double F = Tg[d]-g[d]*Pi; acc[d] += F*p.m[j]; Cj[d] -= F*p.m[i]; w += vij[d]*Tg[d]; }
      w -= Pi*vg;
      de -= 0.5*p.m[j]*w; Cj[3] -= 0.5*p.m[i]*w;
      eav += 0.5*p.m[j]*Pi*vg; Cj[4] += 0.5*p.m[i]*Pi*vg;
    }
    double* Ci = &C[(size_t)i*KC];
    for (int d = 0; d < 3; ++d) Ci[d] += acc[d];
    Ci[3] += de; Ci[4] += eav; Ci[5] += drho; Ci[6] = std::max(Ci[6], mm);
    for (int k = 0; k < 9; ++k) Ci[7+k] += L[k];
  }
}

// ---- cluster pairs: particles sorted (perm), SoA of the sorted copy, clusters of 4
struct CP {
  int nc; std::vector<int> perm;  // sorted index -> original
  std::vector<double> x[3], v[3], vol, m, rho, cs, h, A[9];
  std::vector<int64_t> coff; std::vector<int32_t> cj;  // cluster pair list (J >= I)
  std::vector<double> out[KC];
};
static inline v4 ld(const std::vector<double>& a, int c) { v4 r; __builtin_memcpy(&r, &a[4*c], 32); return r; }
static inline void st(std::vector<double>& a, int c, v4 r) { __builtin_memcpy(&a[4*c], &r, 32); }
static inline v4 bc(double s) { return (v4){s,s,s,s}; }
#ifdef __AVX__
static inline bool any(v4 m) { return __builtin_ia32_movmskpd256(m) != 0; }
static inline v4 vsqrt(v4 a) { return __builtin_ia32_sqrtpd256(a); }
static inline v4 vmax(v4 a, v4 b) { return __builtin_ia32_maxpd256(a, b); }
#else
static inline bool any(v4 m) { return m[0] != 0 || m[1] != 0 || m[2] != 0 || m[3] != 0; }
static inline v4 vsqrt(v4 a) { return (v4){std::sqrt(a[0]), std::sqrt(a[1]), std::sqrt(a[2]), std::sqrt(a[3])}; }
static inline v4 vmax(v4 a, v4 b) { return (v4){std::max(a[0], b[0]), std::max(a[1], b[1]), std::max(a[2], b[2]), std::max(a[3], b[3])}; }
#endif
static inline v4 vsel(v4 msk, v4 a) { return (v4)((__attribute__((vector_size(32))) long long)msk & (__attribute__((vector_size(32))) long long)a); }

void cp_gather(const P& p, CP& c) {  // per step: sorted SoA copies of the fields
  int n4 = c.nc * 4;
  for (int s = 0; s < n4; ++s) {
    int i = c.perm[s];
    if (i < 0) { for (int d=0;d<3;++d){c.x[d][s]=1e9+s;c.v[d][s]=0;} c.vol[s]=0;c.m[s]=0;c.rho[s]=1;c.cs[s]=0;c.h[s]=p.h[0]; for(int k=0;k<9;++k)c.A[k][s]=0; continue; }
    for (int d=0;d<3;++d){c.x[d][s]=p.x[3*i+d];c.v[d][s]=p.v[3*i+d];}
    c.vol[s]=p.vol[i];c.m[s]=p.m[i];c.rho[s]=p.rho[i];c.cs[s]=p.cs[i];c.h[s]=p.h[i]; for(int k=0;k<9;++k)c.A[k][s]=p.A[9*i+k];
  }
}
void cp_pass(CP& c) {
  const v4 al = bc(1), be = bc(2), e2 = bc(0.01), half = bc(0.5), zero = bc(0), one = bc(1), four = bc(4), five = bc(5), sig = bc(SIG);
  for (int k = 0; k < KC; ++k) std::fill(c.out[k].begin(), c.out[k].end(), 0.0);
  const v4 lane = {0,1,2,3};
  for (int I = 0; I < c.nc; ++I) {
    for (int ii = 0; ii < 4; ++ii) {
      int si = 4*I+ii;
      const v4 xi0=bc(c.x[0][si]), xi1=bc(c.x[1][si]), xi2=bc(c.x[2][si]);
      const v4 vi0=bc(c.v[0][si]), vi1=bc(c.v[1][si]), vi2=bc(c.v[2][si]);
      const v4 hi=bc(c.h[si]), Vi=bc(c.vol[si]), mi=bc(c.m[si]), rhoi=bc(c.rho[si]), csi=bc(c.cs[si]);
      v4 Ai[9]; for (int k=0;k<9;++k) Ai[k]=bc(c.A[k][si]);
      v4 acc0=zero,acc1=zero,acc2=zero,de=zero,eav=zero,drho=zero,mm=zero,L[9]; for(int k=0;k<9;++k)L[k]=zero;
      for (int64_t q = c.coff[I]; q < c.coff[I+1]; ++q) {
        int J = c.cj[q];
        v4 dx0=xi0-ld(c.x[0],J), dx1=xi1-ld(c.x[1],J), dx2=xi2-ld(c.x[2],J);
        v4 r2=dx0*dx0+dx1*dx1+dx2*dx2, hij=half*(hi+ld(c.h,J));
        v4 msk = (v4)(r2 < four*hij*hij);
        if (J == I) msk = vsel(msk, (v4)(lane > bc(ii)));
        if (!any(msk)) continue;
        v4 ih=one/hij, r=vsqrt(r2), qq=r*ih, t=one-half*qq, t3=t*t*t;
        v4 ih2=ih*ih; v4 dwr=vsel(msk, sig*ih2*ih2*ih*(-five*t3));
        v4 g0=dx0*dwr,g1=dx1*dwr,g2=dx2*dwr;
        v4 w0=vi0-ld(c.v[0],J), w1=vi1-ld(c.v[1],J), w2=vi2-ld(c.v[2],J);
        v4 vg=w0*g0+w1*g1+w2*g2;
        v4 Vj=ld(c.vol,J), mj=ld(c.m,J);
        drho+=Vj*vg; st(c.out[5],J,ld(c.out[5],J)+Vi*vg);
        v4 w[3]={w0,w1,w2}, g[3]={g0,g1,g2};
        for(int a=0;a<3;++a)for(int b=0;b<3;++b){v4 o=w[a]*g[b]; L[a*3+b]-=o*Vj; st(c.out[7+a*3+b],J,ld(c.out[7+a*3+b],J)-o*Vi);}
        v4 vx=w0*dx0+w1*dx1+w2*dx2;
        v4 ap=vsel(msk,(v4)(vx<zero));
        v4 mu=vsel(ap, hij*vx/(r2+e2*hij*hij));
        v4 cij=half*(csi+ld(c.cs,J)), rij=half*(rhoi+ld(c.rho,J));
        v4 Pi=(-al*cij*mu+be*mu*mu)/rij;
        v4 nmu=-mu; mm=vmax(mm,nmu); st(c.out[6],J,vmax(ld(c.out[6],J),nmu));
        v4 Tg[3]; for(int a=0;a<3;++a){v4 s=zero; for(int b=0;b<3;++b) s+=(Ai[3*a+b]+ld(c.A[3*a+b],J))*g[b]; Tg[a]=s;}
        v4 F0=Tg[0]-g0*Pi,F1=Tg[1]-g1*Pi,F2=Tg[2]-g2*Pi;
        acc0+=F0*mj;acc1+=F1*mj;acc2+=F2*mj;
        st(c.out[0],J,ld(c.out[0],J)-F0*mi); st(c.out[1],J,ld(c.out[1],J)-F1*mi); st(c.out[2],J,ld(c.out[2],J)-F2*mi);
        v4 ww=w0*Tg[0]+w1*Tg[1]+w2*Tg[2]-Pi*vg;
        de-=half*mj*ww; st(c.out[3],J,ld(c.out[3],J)-half*mi*ww);
        eav+=half*mj*Pi*vg; st(c.out[4],J,ld(c.out[4],J)+half*mi*Pi*vg);
      }
      auto hs=[](v4 a){return (a[0]+a[1])+(a[2]+a[3]);};
      c.out[0][si]+=hs(acc0); c.out[1][si]+=hs(acc1); c.out[2][si]+=hs(acc2); c.out[3][si]+=hs(de); c.out[4][si]+=hs(eav); c.out[5][si]+=hs(drho);
      c.out[6][si]=std::max(c.out[6][si], std::max(std::max(mm[0],mm[1]),std::max(mm[2],mm[3])));
      for(int k=0;k<9;++k) c.out[7+k][si]+=hs(L[k]);
    }
  }
}

int main() {
  int ns = 30; double dx = 2e-6; P p; p.n = ns*ns*ns;
  std::mt19937 rng(1); std::uniform_real_distribution<double> U(-0.05, 0.05), U2(-1,1);
  for (int a=0;a<ns;++a)for(int b=0;b<ns;++b)for(int k=0;k<ns;++k){p.x.push_back((a+0.5+U(rng))*dx);p.x.push_back((b+0.5+U(rng))*dx);p.x.push_back((k+0.5+U(rng))*dx);}
  for (int i=0;i<p.n;++i){for(int d=0;d<3;++d)p.v.push_back(U2(rng)*10); p.vol.push_back(dx*dx*dx); p.m.push_back(5850*dx*dx*dx); p.rho.push_back(5850*(1+0.01*U2(rng))); p.cs.push_back(6000); p.h.push_back(1.2*dx);
    double s[9]; for(int k=0;k<9;++k)s[k]=U2(rng)*1e4; for(int a=0;a<3;++a)for(int b=0;b<3;++b)p.A.push_back(0.5*(s[3*a+b]+s[3*b+a]));}
  double sup = 2*1.2*dx*1.1;
  // half Verlet list (cell list brute force over 27 cells)
  int nc = std::max(1,(int)(ns*dx/sup)); double cw = ns*dx/nc;
  auto cell=[&](int i){int c[3];for(int d=0;d<3;++d)c[d]=std::min(nc-1,std::max(0,(int)(p.x[3*i+d]/cw)));return (c[0]*nc+c[1])*nc+c[2];};
  std::vector<std::vector<int>> cells(nc*nc*nc); for(int i=0;i<p.n;++i)cells[cell(i)].push_back(i);
  std::vector<int64_t> off(p.n+1,0); std::vector<int32_t> nb;
  for(int i=0;i<p.n;++i){int c=cell(i),c0=c/(nc*nc),c1=(c/nc)%nc,c2=c%nc; std::vector<int> row;
    for(int a=-1;a<=1;++a)for(int b=-1;b<=1;++b)for(int k=-1;k<=1;++k){int A=c0+a,B=c1+b,K=c2+k; if(A<0||B<0||K<0||A>=nc||B>=nc||K>=nc)continue;
      for(int j:cells[(A*nc+B)*nc+K]) if(j>i){double r2=0;for(int d=0;d<3;++d){double t=p.x[3*i+d]-p.x[3*j+d];r2+=t*t;} if(r2<sup*sup)row.push_back(j);}}
    std::sort(row.begin(),row.end()); for(int j:row)nb.push_back(j); off[i+1]=nb.size();}
  // clusters: sort by fine cells (cluster of 4 = consecutive in a cell-major order of cells of ~dx*1.6)
  CP c; { double fwv[3] = {CW0*dx, CW1*dx, CW2*dx}; int nfv[3]; for(int d=0;d<3;++d) nfv[d]=std::max(1,(int)std::lround(ns*dx/fwv[d]));
    std::vector<std::pair<long,int>> key(p.n);
    for(int i=0;i<p.n;++i){int f[3];for(int d=0;d<3;++d)f[d]=std::min(nfv[d]-1,(int)(p.x[3*i+d]/(ns*dx/nfv[d]))); key[i]={((long)f[0]*nfv[1]+f[1])*nfv[2]+f[2]+0L, i};}
    // within a fine cell order by z (arbitrary), then concatenate; pad each fine cell to a multiple of 4? no: plain concatenation
    std::sort(key.begin(),key.end());
    for(auto& kv:key)c.perm.push_back(kv.second);
    while(c.perm.size()%4)c.perm.push_back(-1);
    c.nc=c.perm.size()/4; }
  int n4=c.nc*4; for(int d=0;d<3;++d){c.x[d].resize(n4);c.v[d].resize(n4);} c.vol.resize(n4);c.m.resize(n4);c.rho.resize(n4);c.cs.resize(n4);c.h.resize(n4); for(int k=0;k<9;++k)c.A[k].resize(n4); for(int k=0;k<KC;++k)c.out[k].resize(n4);
  cp_gather(p,c);
  // cluster bounding boxes; pair list J >= I with bbox distance < sup
  std::vector<double> lo(3*c.nc),hi(3*c.nc);
  for(int I=0;I<c.nc;++I)for(int d=0;d<3;++d){double a=1e300,b=-1e300;for(int l=0;l<4;++l){int s=4*I+l; if(c.perm[s]<0)continue; a=std::min(a,c.x[d][s]);b=std::max(b,c.x[d][s]);} lo[3*I+d]=a;hi[3*I+d]=b;}
  c.coff.assign(c.nc+1,0);
  { // brute force over clusters in a window of indices is not safe; use the particle list: J candidates = clusters of the neighbours of I's particles
    std::vector<int> inv(p.n); for(int s=0;s<n4;++s) if(c.perm[s]>=0) inv[c.perm[s]]=s;
    std::vector<int32_t> cand;
    for(int I=0;I<c.nc;++I){cand.clear(); cand.push_back(I);
      for(int l=0;l<4;++l){int s=4*I+l; int i=c.perm[s]; if(i<0)continue;
        // full neighbourhood of i (both directions) from the cell list
        int cc=cell(i),c0=cc/(nc*nc),c1=(cc/nc)%nc,c2=cc%nc;
        for(int a=-1;a<=1;++a)for(int b=-1;b<=1;++b)for(int k=-1;k<=1;++k){int A=c0+a,B=c1+b,K=c2+k; if(A<0||B<0||K<0||A>=nc||B>=nc||K>=nc)continue;
          for(int j:cells[(A*nc+B)*nc+K]){double r2=0;for(int d=0;d<3;++d){double t=p.x[3*i+d]-p.x[3*j+d];r2+=t*t;} if(r2<sup*sup){int J=inv[j]/4; if(J>I)cand.push_back(J);}}}}
      std::sort(cand.begin(),cand.end()); cand.erase(std::unique(cand.begin(),cand.end()),cand.end());
      for(int J:cand)c.cj.push_back(J);
      c.coff[I+1]=c.cj.size();}
  }
  std::vector<double> C((size_t)p.n*KC);
  auto tm=[&](auto f, int reps){std::vector<double> t; for(int r=0;r<reps;++r){auto a=std::chrono::steady_clock::now(); f(); t.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now()-a).count());} std::sort(t.begin(),t.end()); return t[t.size()/2];};
  double tr = tm([&]{ref_pass(p,off,nb,C);}, 7);
  double tg = tm([&]{cp_gather(p,c);}, 7);
  double tc = tm([&]{cp_pass(c);}, 7);
  // compare
  double err=0, scale=0; int inv_ok=0;
  for(int s=0;s<n4;++s){int i=c.perm[s]; if(i<0)continue; for(int k=0;k<KC;++k){double a=C[(size_t)i*KC+k], b=c.out[k][s]; err=std::max(err,std::fabs(a-b)); } }
  for(int k=0;k<KC;++k){double mx=0; for(int i=0;i<p.n;++i) mx=std::max(mx,std::fabs(C[(size_t)i*KC+k])); scale=std::max(scale,mx);} (void)inv_ok;
  long kept=0; for(int i=0;i<p.n;++i) for(int64_t q=off[i];q<off[i+1];++q){int j=nb[q]; double r2=0; for(int d=0;d<3;++d){double t=p.x[3*i+d]-p.x[3*j+d];r2+=t*t;} kept += r2 < 4*1.44*dx*dx;}
  // one JSON line on stdout (benchmarks/cluster_pair.py collects it)
  printf("{\"particles\": %d, \"half_pairs_in_support\": %ld, \"cluster_pairs\": %zu, "
         "\"lane_efficiency\": %.4f, \"cluster_shape_dx\": [%g, %g, %g], \"ref_pass_s\": %.6f, "
         "\"cluster_gather_s\": %.6f, \"cluster_pass_s\": %.6f, \"max_abs_diff\": %.4e, \"scale\": %.4e}\n",
         p.n, kept, c.cj.size(), kept / (16.0 * c.cj.size()), CW0, CW1, CW2, tr, tg, tc, err, scale);
  return err <= 1e-12 * scale ? 0 : 2;
}
