# Actions against budget (Fig. 8): the data of fig8_actions_vs_budget.csv (series, x, xtick, y, err)
set title "Actions against budget (Fig. 8)"
set xlabel "budget (rollouts per decision)"
set ylabel "actions per retrieval"
set key outside right top
set grid ytics
set yrange [0:*]
set bars small
set logscale x 2
set offsets graph 0.05, graph 0.05, 0, 0
set xtics (10, 20, 50)
$s0 << EOD
10 2.48268398 0.0798948189
20 2.38614719 0.0624900433
50 2.36363636 0
EOD
$s1 << EOD
10 2.55670996 0.0743084203
20 2.60952381 0.0264380952
50 2.45454545 0
EOD
$s2 << EOD
10 2.50142857 0.0825688
20 2.52451128 0.173800981
50 2.57 0.0339989176
EOD
$s3 << EOD
10 2.50142857 0.0825688
20 2.52827068 0.131884023
50 2.47619048 0
EOD
set terminal pngcairo size 960,560 font "sans,11"
set output "fig8_actions_vs_budget.png"
plot $s0 using 1:2:3 with yerrorlines lw 2 pt 7 title "MORE (10%)", $s1 using 1:2:3 with yerrorlines lw 2 pt 7 title "MORE (25%)", $s2 using 1:2:3 with yerrorlines lw 2 pt 7 title "MORE (50%)", $s3 using 1:2:3 with yerrorlines lw 2 pt 7 title "MORE (100%)"
set terminal svg size 960,560 font "sans,11"
set output "fig8_actions_vs_budget.svg"
replot
unset output
