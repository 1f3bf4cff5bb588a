# gnuplot script written by qbatch-bench; run it from any directory: gnuplot slerp-high.gp
cd 'docs/plots'
set datafile missing '?'
set logscale x 10
set logscale y 10
set xlabel 'batch size n (elements)'
set ylabel 'throughput (Melem/s)'
set title 'slerp-high: throughput against batch size (Intel(R) Xeon(R) Processor)' noenhanced
set key outside right top noenhanced
set grid
set xrange [42.6667:1.2e+07]
roof0 = 246.308
roof1 = 500.299
set terminal pngcairo size 1200,700 noenhanced
set output 'slerp-high.png'
plot 'slerp-high.dat' using 1:2 with linespoints lw 2 dt 1 title 'scalar, 1 thr', \
     'slerp-high.dat' using 1:3 with linespoints lw 2 dt 1 title 'sse41, 1 thr', \
     'slerp-high.dat' using 1:4 with linespoints lw 2 dt 1 title 'avx2, 1 thr', \
     'slerp-high.dat' using 1:5 with linespoints lw 2 dt 1 title 'avx512, 1 thr', \
     'slerp-high.dat' using 1:6 with linespoints lw 2 dt 1 title 'peer:cglm, 1 thr', \
     'slerp-high.dat' using 1:7 with linespoints lw 2 dt 1 title 'peer:eigen, 1 thr', \
     'slerp-high.dat' using 1:8 with linespoints lw 2 dt 1 title 'peer:lie, 1 thr', \
     'slerp-high.dat' using 1:9 with linespoints lw 2 dt 2 title 'scalar, 2 thr', \
     'slerp-high.dat' using 1:10 with linespoints lw 2 dt 2 title 'sse41, 2 thr', \
     'slerp-high.dat' using 1:11 with linespoints lw 2 dt 2 title 'avx2, 2 thr', \
     'slerp-high.dat' using 1:12 with linespoints lw 2 dt 2 title 'avx512, 2 thr', \
     'slerp-high.dat' using 1:13 with linespoints lw 2 dt 2 title 'opencl, 2 thr', \
     roof0 with lines lw 3 lc rgb '#000000' title 'STREAM roof, 1 thr (52 B/elem)', \
     roof1 with lines lw 3 lc rgb '#555555' title 'STREAM roof, 2 thr (52 B/elem)'
set terminal svg size 1200,700 noenhanced
set output 'slerp-high.svg'
plot 'slerp-high.dat' using 1:2 with linespoints lw 2 dt 1 title 'scalar, 1 thr', \
     'slerp-high.dat' using 1:3 with linespoints lw 2 dt 1 title 'sse41, 1 thr', \
     'slerp-high.dat' using 1:4 with linespoints lw 2 dt 1 title 'avx2, 1 thr', \
     'slerp-high.dat' using 1:5 with linespoints lw 2 dt 1 title 'avx512, 1 thr', \
     'slerp-high.dat' using 1:6 with linespoints lw 2 dt 1 title 'peer:cglm, 1 thr', \
     'slerp-high.dat' using 1:7 with linespoints lw 2 dt 1 title 'peer:eigen, 1 thr', \
     'slerp-high.dat' using 1:8 with linespoints lw 2 dt 1 title 'peer:lie, 1 thr', \
     'slerp-high.dat' using 1:9 with linespoints lw 2 dt 2 title 'scalar, 2 thr', \
     'slerp-high.dat' using 1:10 with linespoints lw 2 dt 2 title 'sse41, 2 thr', \
     'slerp-high.dat' using 1:11 with linespoints lw 2 dt 2 title 'avx2, 2 thr', \
     'slerp-high.dat' using 1:12 with linespoints lw 2 dt 2 title 'avx512, 2 thr', \
     'slerp-high.dat' using 1:13 with linespoints lw 2 dt 2 title 'opencl, 2 thr', \
     roof0 with lines lw 3 lc rgb '#000000' title 'STREAM roof, 1 thr (52 B/elem)', \
     roof1 with lines lw 3 lc rgb '#555555' title 'STREAM roof, 2 thr (52 B/elem)'
