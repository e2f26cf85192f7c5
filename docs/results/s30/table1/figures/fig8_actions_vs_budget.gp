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
10 2.97985914 0.331809404
20 2.48571429 0.113714547
50 2.44761905 0.136098425
EOD
$s1 << EOD
10 2.74853801 0.0811695906
20 2.74853801 0.0811695906
50 2.77777778 0
EOD
set terminal pngcairo size 960,560 font "sans,11"
set output "fig8_actions_vs_budget.png"
plot $s0 using 1:2:3 with yerrorlines lw 2 pt 7 title "MCTS (100%)", $s1 using 1:2:3 with yerrorlines lw 2 pt 7 title "MORE (100%)"
set terminal svg size 960,560 font "sans,11"
set output "fig8_actions_vs_budget.svg"
replot
unset output
