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
16 4.92395435 0
EOD
$s1 << EOD
16 6.78546516 0
EOD
$s2 << EOD
16 8.83389343 0
EOD
$s3 << EOD
16 6.30031864 0
EOD
$s4 << EOD
16 6.17415781 0
EOD
$s5 << EOD
16 6.19373837 0
EOD
$s6 << EOD
16 6.18695993 0
EOD
$s7 << EOD
16 6.31658887 0
EOD
$s8 << EOD
16 6.29641297 0
EOD
$s9 << EOD
16 6.18953762 0
EOD
$s10 << EOD
16 6.32414588 0
EOD
$s11 << EOD
16 6.79859748 0
EOD
$s12 << EOD
16 6.91721466 0
EOD
$s13 << EOD
16 6.54889135 0
EOD
$s14 << EOD
16 6.71773394 0
EOD
$s15 << EOD
16 1 0
EOD
set terminal pngcairo size 960,560 font "sans,11"
set output "throughput_batch_vs_threads.png"
plot $s0 using 1:2:3 with yerrorlines lw 2 pt 7 title "MCTS-10 (100%)", $s1 using 1:2:3 with yerrorlines lw 2 pt 7 title "MCTS-20 (100%)", $s2 using 1:2:3 with yerrorlines lw 2 pt 7 title "MCTS-50 (100%)", $s3 using 1:2:3 with yerrorlines lw 2 pt 7 title "MORE-10 (10%)", $s4 using 1:2:3 with yerrorlines lw 2 pt 7 title "MORE-10 (100%)", $s5 using 1:2:3 with yerrorlines lw 2 pt 7 title "MORE-10 (25%)", $s6 using 1:2:3 with yerrorlines lw 2 pt 7 title "MORE-10 (50%)", $s7 using 1:2:3 with yerrorlines lw 2 pt 7 title "MORE-20 (10%)", $s8 using 1:2:3 with yerrorlines lw 2 pt 7 title "MORE-20 (100%)", $s9 using 1:2:3 with yerrorlines lw 2 pt 7 title "MORE-20 (25%)", $s10 using 1:2:3 with yerrorlines lw 2 pt 7 title "MORE-20 (50%)", $s11 using 1:2:3 with yerrorlines lw 2 pt 7 title "MORE-50 (10%)", $s12 using 1:2:3 with yerrorlines lw 2 pt 7 title "MORE-50 (100%)", $s13 using 1:2:3 with yerrorlines lw 2 pt 7 title "MORE-50 (25%)", $s14 using 1:2:3 with yerrorlines lw 2 pt 7 title "MORE-50 (50%)", $s15 using 1:2:3 with yerrorlines lw 2 pt 7 title "PPN (100%)"
set terminal svg size 960,560 font "sans,11"
set output "throughput_batch_vs_threads.svg"
replot
unset output
