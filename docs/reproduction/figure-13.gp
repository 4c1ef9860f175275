set terminal pngcairo size 1520,1210 enhanced font ',10'
set output 'docs/reproduction/figure-13.png'
set multiplot layout 4,4 rowsfirst margins 0.06,0.98,0.05,0.934 spacing 0.06,0.062 title 'Figure 13 layout: pre-compression 0.2 m, plate 0.4 m (paper: 0.200 m, 0.4 m), sweep paper-coarse. Pull-off force (POF) across, static friction (SF) down' noenhanced
set xrange [0:143.9]
set yrange [0:1242.84]
set grid
set key left top samplen 1 spacing 0.9 font ',8'
set xlabel 'sinkage z [mm]' offset 0,0.5
set ylabel 'p [kPa]' offset 1.5,0
set title 'SF 0.2, POF 0 N' noenhanced
plot 'docs/reproduction/figure-13.dat' index 0 using 1:2 with points pt 7 ps 0.35 lc rgb '#1f77b4' title 'DEM', \
     'docs/reproduction/figure-13.dat' index 1 using 1:2 with lines lw 2 lc rgb '#d62728' title 'k = 1801, n = 1.09'
set title 'SF 0.2, POF -20 N' noenhanced
plot 'docs/reproduction/figure-13.dat' index 2 using 1:2 with points pt 7 ps 0.35 lc rgb '#1f77b4' title 'DEM', \
     'docs/reproduction/figure-13.dat' index 3 using 1:2 with lines lw 2 lc rgb '#d62728' title 'k = 13192, n = 1.60'
set title 'SF 0.2, POF -40 N' noenhanced
plot 'docs/reproduction/figure-13.dat' index 4 using 1:2 with points pt 7 ps 0.35 lc rgb '#1f77b4' title 'DEM', \
     'docs/reproduction/figure-13.dat' index 5 using 1:2 with lines lw 2 lc rgb '#d62728' title 'k = 2916, n = 0.68'
set title 'SF 0.2, POF -60 N' noenhanced
plot 'docs/reproduction/figure-13.dat' index 6 using 1:2 with points pt 7 ps 0.35 lc rgb '#1f77b4' title 'DEM', \
     'docs/reproduction/figure-13.dat' index 7 using 1:2 with lines lw 2 lc rgb '#d62728' title 'k = 4047, n = 0.78'
set title 'SF 0.4, POF 0 N' noenhanced
plot 'docs/reproduction/figure-13.dat' index 8 using 1:2 with points pt 7 ps 0.35 lc rgb '#1f77b4' title 'DEM', \
     'docs/reproduction/figure-13.dat' index 9 using 1:2 with lines lw 2 lc rgb '#d62728' title 'k = 6784, n = 1.26'
set title 'SF 0.4, POF -20 N' noenhanced
plot 'docs/reproduction/figure-13.dat' index 10 using 1:2 with points pt 7 ps 0.35 lc rgb '#1f77b4' title 'DEM', \
     'docs/reproduction/figure-13.dat' index 11 using 1:2 with lines lw 2 lc rgb '#d62728' title 'k = 14205, n = 1.45'
set title 'SF 0.4, POF -40 N (no result)' noenhanced
plot 1/0 notitle
set title 'SF 0.4, POF -60 N' noenhanced
plot 'docs/reproduction/figure-13.dat' index 12 using 1:2 with points pt 7 ps 0.35 lc rgb '#1f77b4' title 'DEM', \
     'docs/reproduction/figure-13.dat' index 13 using 1:2 with lines lw 2 lc rgb '#d62728' title 'k = 5680, n = 0.81'
set title 'SF 0.6, POF 0 N' noenhanced
plot 'docs/reproduction/figure-13.dat' index 14 using 1:2 with points pt 7 ps 0.35 lc rgb '#1f77b4' title 'DEM', \
     'docs/reproduction/figure-13.dat' index 15 using 1:2 with lines lw 2 lc rgb '#d62728' title 'k = 8415, n = 1.33'
set title 'SF 0.6, POF -20 N (no result)' noenhanced
plot 1/0 notitle
set title 'SF 0.6, POF -40 N (no result)' noenhanced
plot 1/0 notitle
set title 'SF 0.6, POF -60 N (no result)' noenhanced
plot 1/0 notitle
set title 'SF 0.8, POF 0 N (no result)' noenhanced
plot 1/0 notitle
set title 'SF 0.8, POF -20 N (no result)' noenhanced
plot 1/0 notitle
set title 'SF 0.8, POF -40 N' noenhanced
plot 'docs/reproduction/figure-13.dat' index 16 using 1:2 with points pt 7 ps 0.35 lc rgb '#1f77b4' title 'DEM', \
     'docs/reproduction/figure-13.dat' index 17 using 1:2 with lines lw 2 lc rgb '#d62728' title 'k = 10492, n = 1.15'
set title 'SF 0.8, POF -60 N' noenhanced
plot 'docs/reproduction/figure-13.dat' index 18 using 1:2 with points pt 7 ps 0.35 lc rgb '#1f77b4' title 'DEM', \
     'docs/reproduction/figure-13.dat' index 19 using 1:2 with lines lw 2 lc rgb '#d62728' title 'k = 5144, n = 0.82'
unset multiplot
