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
10 2.92060606 0.311567453
20 2.63333333 0.257781933
50 2.37705628 0.0832020157
EOD
$s1 << EOD
10 2.65736842 0.0745136842
20 2.68421053 0
50 2.68421053 0
EOD
$s2 << EOD
50 2 0
EOD
$s3 << EOD
50 2.08888889 0.151106301
EOD
set terminal pngcairo size 960,560 font "sans,11"
set output "fig8_actions_vs_budget.png"
plot $s0 using 1:2:3 with yerrorlines lw 2 pt 7 title "MCTS (100%), hard", $s1 using 1:2:3 with yerrorlines lw 2 pt 7 title "MORE (100%), hard", $s2 using 1:2:3 with yerrorlines lw 2 pt 7 title "MCTS (100%), simple", $s3 using 1:2:3 with yerrorlines lw 2 pt 7 title "MORE (100%), simple"
set terminal svg size 960,560 font "sans,11"
set output "fig8_actions_vs_budget.svg"
replot
unset output
