# bench/scaling.sh's plot: ns per grain-step (medians, bars min..max) and peak memory per grain
# against N, for one and two threads: this run (summary.dat) and, for the CPU time, the earlier
# runs kept beside it (summary_run1.dat, summary_run2.dat). Run from the repository root.
set terminal pngcairo size 1000,420 font ",10" noenhanced
set output "bench/scaling/scaling.png.part"
set multiplot layout 1,2
set logscale x
set xrange [500:2e6]
set xlabel "grains N"
set ylabel "ns per grain-step"
set key top left
set grid
set title "cost per grain-step, wide pre-filled silo (bench/scaling.sh); wall clock unless marked"
set logscale y
plot "bench/scaling/summary.dat" using ($2==1?$1:1/0):3:4:5 with yerrorlines title "1 thread (CPU 1)", \
     "" using ($2==2?$1:1/0):3:4:5 with yerrorlines title "2 threads", \
     "" using ($2==1?$1:1/0):6 with linespoints lw 2 title "1 thread, CPU time, this run (run 3)", \
     "bench/scaling/summary_run1.dat" using ($2==1?$1:1/0):6 with linespoints lw 2 dt 2 title "1 thread, CPU time, run 1", \
     "bench/scaling/summary_run2.dat" using ($2==1?$1:1/0):6 with linespoints lw 2 dt 3 title "1 thread, CPU time, run 2"
set ylabel "peak resident memory / N (bytes per grain)"
set title "memory (getrusage ru_maxrss, whole process)"
plot "bench/scaling/summary.dat" using ($2==1?$1:1/0):8 with linespoints title "1 thread", \
     "" using ($2==2?$1:1/0):8 with linespoints title "2 threads"
unset multiplot
set output
system("mv bench/scaling/scaling.png.part bench/scaling/scaling.png")
