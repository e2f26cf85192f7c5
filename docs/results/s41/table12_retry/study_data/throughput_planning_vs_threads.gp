# Planning time per decision against tree threads: the data of throughput_planning_vs_threads.csv (series, x, xtick, y, err)
set title "Planning time per decision against tree threads"
set xlabel "tree threads"
set ylabel "planning time per decision (s)"
set key outside right top
set grid ytics
set yrange [0:*]
set bars small
set logscale x 2
set offsets graph 0.05, graph 0.05, 0, 0
set xtics (16)
$s0 << EOD
16 0.0370881846 0
EOD
$s1 << EOD
16 0.0586943464 0
EOD
$s2 << EOD
16 0.0672207895 0
EOD
$s3 << EOD
16 0.0359016348 0
EOD
$s4 << EOD
16 0.0409764505 0
EOD
$s5 << EOD
16 0.0519566356 0
EOD
$s6 << EOD
16 0.0114383183 0
EOD
set terminal pngcairo size 960,560 font "sans,11"
set output "throughput_planning_vs_threads.png"
plot $s0 using 1:2:3 with yerrorlines lw 2 pt 7 title "MCTS-10 (100%)", $s1 using 1:2:3 with yerrorlines lw 2 pt 7 title "MCTS-20 (100%)", $s2 using 1:2:3 with yerrorlines lw 2 pt 7 title "MCTS-50 (100%)", $s3 using 1:2:3 with yerrorlines lw 2 pt 7 title "MORE-10 (100%)", $s4 using 1:2:3 with yerrorlines lw 2 pt 7 title "MORE-20 (100%)", $s5 using 1:2:3 with yerrorlines lw 2 pt 7 title "MORE-50 (100%)", $s6 using 1:2:3 with yerrorlines lw 2 pt 7 title "PPN (100%)"
set terminal svg size 960,560 font "sans,11"
set output "throughput_planning_vs_threads.svg"
replot
unset output
