import mpmath as mp
mp.mp.dps = 40
def fit(name, f, a, b, N):
    c, err = mp.chebyfit(f, [a, b], N, error=True)
    # chebyfit returns highest degree first
    print(name, "N=%d maxerr=%.3e" % (N, float(err)))
    print("   ", ", ".join("%.9eF" % float(x) for x in reversed(c)))
P4 = mp.pi/4
t8 = mp.tan(mp.pi/8)
for N in (3,4,5):
    fit("sinc(z)", lambda z: mp.sin(mp.sqrt(z))/mp.sqrt(z) if z>0 else mp.mpf(1), 0, P4**2, N)
for N in (4,5,6):
    fit("cos(z)", lambda z: mp.cos(mp.sqrt(z)), 0, P4**2, N)
for N in (5,6,7,8):
    fit("atanc(z)", lambda z: mp.atan(mp.sqrt(z))/mp.sqrt(z) if z>0 else mp.mpf(1), 0, t8**2, N)
