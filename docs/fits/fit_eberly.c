#include <math.h>
#include <stdio.h>
static double approx(int n, double mu, double t, double x){ double acc=1;
  for(int k=n;k>=1;k--){ double b=(t*t-(double)k*k)/(k*(2.0*k+1))*(x-1); if(k==n) b*=mu; acc=1+b*acc; } return t*acc; }
/* coefficient for q1: f(2t, x')/(2x'), x' = cos(A), A = theta/2 in [0, pi/4]; t in [0,1] */
static double maxerr(int n,double mu){ double m=0; for(int i=0;i<=300;i++){ double A=(M_PI/4)*i/300.0; double xp=cos(A); for(int j=0;j<=200;j++){ double t=j/200.0; double th=2*A; double f= th<1e-9? t : sin(t*th)/sin(th); double e=fabs(approx(n,mu,2*t,xp)/(2*xp)-f); if(e>m)m=e; }} return m; }
int main(){ for(int n=3;n<=7;n++){ double best=1e9,bm=1; for(double mu=0.8;mu<2.5;mu+=0.0005){ double e=maxerr(n,mu); if(e<best){best=e;bm=mu;} } printf("n=%d mu=%.4f err=%.3e (mu=1: %.3e)\n",n,bm,best,maxerr(n,1)); } }
