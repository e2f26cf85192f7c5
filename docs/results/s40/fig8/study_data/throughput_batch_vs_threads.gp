# Mean batch size against tree threads: the data of throughput_batch_vs_threads.csv (series, x, xtick, y, err)
set title "Mean batch size against tree threads"
set xlabel "tree threads"
set ylabel "mean states per forward pass"
set key outside right top
set grid ytics
set yrange [0:*]
set bars small
set logscale x 2
set offsets graph 0.05, graph 0.05, 0, 0
set xtics (16)
$s0 << EOD
16 4.43530273 0
EOD
$s1 << EOD
16 4.41932292 0
EOD
$s2 << EOD
16 4.39845532 0
EOD
$s3 << EOD
16 4.34065305 0
EOD
$s4 << EOD
16 4.48638396 0
EOD
$s5 << EOD
16 4.40395856 0
EOD
$s6 << EOD
16 4.36408825 0
EOD
$s7 << EOD
16 4.49748017 0
EOD
$s8 << EOD
16 4.67512814 0
EOD
$s9 << EOD
16 4.84101159 0
EOD
$s10 << EOD
16 4.55271888 0
EOD
$s11 << EOD
16 4.74693838 0
EOD
set terminal pngcairo size 960,560 font "sans,11"
set output "throughput_batch_vs_threads.png"
plot $s0 using 1:2:3 with yerrorlines lw 2 pt 7 title "MORE-10 (10%)", $s1 using 1:2:3 with yerrorlines lw 2 pt 7 title "MORE-10 (100%)", $s2 using 1:2:3 with yerrorlines lw 2 pt 7 title "MORE-10 (25%)", $s3 using 1:2:3 with yerrorlines lw 2 pt 7 title "MORE-10 (50%)", $s4 using 1:2:3 with yerrorlines lw 2 pt 7 title "MORE-20 (10%)", $s5 using 1:2:3 with yerrorlines lw 2 pt 7 title "MORE-20 (100%)", $s6 using 1:2:3 with yerrorlines lw 2 pt 7 title "MORE-20 (25%)", $s7 using 1:2:3 with yerrorlines lw 2 pt 7 title "MORE-20 (50%)", $s8 using 1:2:3 with yerrorlines lw 2 pt 7 title "MORE-50 (10%)", $s9 using 1:2:3 with yerrorlines lw 2 pt 7 title "MORE-50 (100%)", $s10 using 1:2:3 with yerrorlines lw 2 pt 7 title "MORE-50 (25%)", $s11 using 1:2:3 with yerrorlines lw 2 pt 7 title "MORE-50 (50%)"
set terminal svg size 960,560 font "sans,11"
set output "throughput_batch_vs_threads.svg"
replot
unset output
