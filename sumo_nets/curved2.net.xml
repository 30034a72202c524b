<?xml version="1.0" encoding="UTF-8"?>

<!-- generated on 2026-12-15T03:25:50.966756+00:00 by Eclipse SUMO netconvert 1.28.0
<netconvertConfiguration xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/netconvertConfiguration.xsd">

    <input>
        <node-files value="curved2.nod.xml"/>
        <edge-files value="curved2.edg.xml"/>
    </input>

    <output>
        <output-file value="curved2.net.xml"/>
    </output>

    <processing>
        <offset.disable-normalization value="true"/>
    </processing>

    <junctions>
        <no-turnarounds value="true"/>
    </junctions>

    <report>
        <no-warnings value="true"/>
    </report>

</netconvertConfiguration>
-->

<net version="1.20" junctionCornerDetail="5" limitTurnSpeed="5.50" xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/net_file.xsd">

    <location netOffset="0.00,0.00" convBoundary="0.00,0.00,1921.35,140.37" origBoundary="0.00,0.00,1921.35,140.37" projParameter="!"/>

    <edge id=":c1n1_0" function="internal">
        <lane id=":c1n1_0_0" index="0" speed="50.00" length="0.28" width="3.70" shape="199.79,2.28 200.10,2.33"/>
        <lane id=":c1n1_0_1" index="1" speed="50.00" length="0.28" width="3.70" shape="199.21,5.94 199.46,5.98"/>
    </edge>
    <edge id=":c1n2_0" function="internal">
        <lane id=":c1n2_0_0" index="0" speed="50.00" length="0.28" width="3.70" shape="253.09,16.30 253.39,16.41"/>
        <lane id=":c1n2_0_1" index="1" speed="50.00" length="0.28" width="3.70" shape="251.86,19.79 252.09,19.87"/>
    </edge>
    <edge id=":c1n3_0" function="internal">
        <lane id=":c1n3_0_0" index="0" speed="50.00" length="0.29" width="3.70" shape="302.95,39.78 303.22,39.94"/>
        <lane id=":c1n3_0_1" index="1" speed="50.00" length="0.29" width="3.70" shape="301.10,42.98 301.33,43.11"/>
    </edge>
    <edge id=":c2n1_0" function="internal">
        <lane id=":c2n1_0_0" index="0" speed="50.00" length="0.28" width="3.70" shape="384.35,97.27 384.57,97.40"/>
        <lane id=":c2n1_0_1" index="1" speed="50.00" length="0.28" width="3.70" shape="382.45,100.44 382.72,100.60"/>
    </edge>
    <edge id=":c2n2_0" function="internal">
        <lane id=":c2n2_0_0" index="0" speed="50.00" length="0.29" width="3.70" shape="433.58,120.50 433.83,120.59"/>
        <lane id=":c2n2_0_1" index="1" speed="50.00" length="0.29" width="3.70" shape="432.29,123.96 432.59,124.07"/>
    </edge>
    <edge id=":c2n3_0" function="internal">
        <lane id=":c2n3_0_0" index="0" speed="50.00" length="0.28" width="3.70" shape="486.22,134.39 486.47,134.44"/>
        <lane id=":c2n3_0_1" index="1" speed="50.00" length="0.28" width="3.70" shape="485.58,138.04 485.89,138.09"/>
    </edge>
    <edge id=":c2n4_0" function="internal">
        <lane id=":c2n4_0_0" index="0" speed="50.00" length="0.29" width="3.70" shape="535.54,138.52 535.80,138.52"/>
        <lane id=":c2n4_0_1" index="1" speed="50.00" length="0.29" width="3.70" shape="535.51,142.22 535.83,142.22"/>
    </edge>
    <edge id=":c2n5_0" function="internal">
        <lane id=":c2n5_0_0" index="0" speed="50.00" length="0.28" width="3.70" shape="584.88,134.44 585.13,134.39"/>
        <lane id=":c2n5_0_1" index="1" speed="50.00" length="0.28" width="3.70" shape="585.46,138.09 585.77,138.04"/>
    </edge>
    <edge id=":c2n6_0" function="internal">
        <lane id=":c2n6_0_0" index="0" speed="50.00" length="0.29" width="3.70" shape="637.52,120.59 637.77,120.50"/>
        <lane id=":c2n6_0_1" index="1" speed="50.00" length="0.29" width="3.70" shape="638.76,124.07 639.06,123.96"/>
    </edge>
    <edge id=":c2n7_0" function="internal">
        <lane id=":c2n7_0_0" index="0" speed="50.00" length="0.28" width="3.70" shape="686.78,97.40 687.00,97.27"/>
        <lane id=":c2n7_0_1" index="1" speed="50.00" length="0.28" width="3.70" shape="688.63,100.60 688.90,100.44"/>
    </edge>
    <edge id=":c3n1_0" function="internal">
        <lane id=":c3n1_0_0" index="0" speed="50.00" length="0.29" width="3.70" shape="768.12,39.94 768.39,39.78"/>
        <lane id=":c3n1_0_1" index="1" speed="50.00" length="0.29" width="3.70" shape="770.02,43.11 770.24,42.98"/>
    </edge>
    <edge id=":c3n2_0" function="internal">
        <lane id=":c3n2_0_0" index="0" speed="50.00" length="0.28" width="3.70" shape="817.96,16.41 818.26,16.30"/>
        <lane id=":c3n2_0_1" index="1" speed="50.00" length="0.28" width="3.70" shape="819.26,19.87 819.49,19.79"/>
    </edge>
    <edge id=":c3n3_0" function="internal">
        <lane id=":c3n3_0_0" index="0" speed="50.00" length="0.28" width="3.70" shape="871.25,2.33 871.56,2.28"/>
        <lane id=":c3n3_0_1" index="1" speed="50.00" length="0.28" width="3.70" shape="871.89,5.98 872.14,5.93"/>
    </edge>
    <edge id=":n1_0" function="internal">
        <lane id=":n1_0_0" index="0" speed="50.00" length="0.30" width="3.70" shape="149.85,-1.85 150.16,-1.85"/>
        <lane id=":n1_0_1" index="1" speed="50.00" length="0.30" width="3.70" shape="149.85,1.85 150.13,1.85"/>
    </edge>
    <edge id=":n2_0" function="internal">
        <lane id=":n2_0_0" index="0" speed="50.00" length="0.30" width="3.70" shape="343.90,68.67 344.13,68.86"/>
        <lane id=":n2_0_1" index="1" speed="50.00" length="0.30" width="3.70" shape="341.55,71.52 341.78,71.71"/>
    </edge>
    <edge id=":n3_0" function="internal">
        <lane id=":n3_0_0" index="0" speed="50.00" length="0.30" width="3.70" shape="727.22,68.86 727.45,68.67"/>
        <lane id=":n3_0_1" index="1" speed="50.00" length="0.30" width="3.70" shape="729.57,71.71 729.80,71.52"/>
    </edge>
    <edge id=":n4_0" function="internal">
        <lane id=":n4_0_0" index="0" speed="50.00" length="0.30" width="3.70" shape="921.19,-1.85 921.50,-1.85"/>
        <lane id=":n4_0_1" index="1" speed="50.00" length="0.30" width="3.70" shape="921.22,1.85 921.50,1.85"/>
    </edge>

    <edge id="c1a" from="n1" to="c1n1" priority="-1" spreadType="center" shape="150.00,0.00 154.99,0.04 159.97,0.17 164.95,0.37 169.93,0.66 174.90,1.04 179.87,1.49 184.83,2.03 189.78,2.65 194.71,3.35 199.64,4.13">
        <lane id="c1a_0" index="0" speed="50.00" length="49.58" width="3.70" shape="150.16,-1.85 155.02,-1.81 160.03,-1.68 165.04,-1.48 170.05,-1.19 175.05,-0.80 180.05,-0.35 185.05,0.19 190.02,0.82 194.98,1.52 199.79,2.28"/>
        <lane id="c1a_1" index="1" speed="50.00" length="49.58" width="3.70" shape="150.13,1.85 154.96,1.89 159.91,2.02 164.86,2.22 169.81,2.51 174.75,2.88 179.69,3.33 184.61,3.87 189.54,4.48 194.44,5.18 199.21,5.94"/>
    </edge>
    <edge id="c1b" from="c1n1" to="c1n2" priority="-1" spreadType="center" shape="199.64,4.13 204.55,5.00 209.44,5.95 214.32,6.98 219.18,8.09 224.03,9.28 228.85,10.55 233.65,11.90 238.43,13.33 243.18,14.84 247.91,16.43 252.61,18.09">
        <lane id="c1b_0" index="0" speed="50.00" length="54.57" width="3.70" shape="200.10,2.33 204.89,3.18 209.81,4.14 214.72,5.17 219.61,6.29 224.49,7.49 229.34,8.77 234.17,10.12 238.98,11.56 243.75,13.08 248.51,14.68 253.09,16.30"/>
        <lane id="c1b_1" index="1" speed="50.00" length="54.57" width="3.70" shape="199.46,5.98 204.21,6.82 209.07,7.76 213.92,8.79 218.75,9.89 223.57,11.07 228.36,12.33 233.13,13.68 237.88,15.10 242.61,16.60 247.31,18.18 251.86,19.79"/>
    </edge>
    <edge id="c1c" from="c1n2" to="c1n3" priority="-1" spreadType="center" shape="252.61,18.09 257.28,19.84 261.92,21.66 266.53,23.56 271.11,25.53 275.65,27.58 280.17,29.71 284.64,31.91 289.08,34.19 293.48,36.53 297.84,38.95 302.15,41.45">
        <lane id="c1c_0" index="0" speed="50.00" length="54.56" width="3.70" shape="253.39,16.41 257.94,18.11 262.61,19.94 267.25,21.86 271.86,23.84 276.43,25.90 280.97,28.04 285.47,30.26 289.94,32.55 294.36,34.90 298.75,37.34 302.95,39.78"/>
        <lane id="c1c_1" index="1" speed="50.00" length="54.56" width="3.70" shape="252.09,19.87 256.62,21.57 261.23,23.38 265.81,25.26 270.36,27.22 274.87,29.26 279.37,31.38 283.81,33.56 288.22,35.83 292.60,38.16 296.93,40.56 301.10,42.98"/>
    </edge>
    <edge id="c1d" from="c1n3" to="n2" priority="-1" spreadType="center" shape="302.15,41.45 306.43,44.01 310.66,46.65 314.85,49.35 319.00,52.13 323.09,54.97 327.14,57.88 331.14,60.86 335.09,63.90 338.99,67.01 342.84,70.19">
        <lane id="c1d_0" index="0" speed="50.00" length="49.58" width="3.70" shape="303.22,39.94 307.39,42.43 311.65,45.09 315.87,47.80 320.04,50.60 324.16,53.46 328.23,56.39 332.26,59.39 336.23,62.44 340.16,65.57 343.90,68.67"/>
        <lane id="c1d_1" index="1" speed="50.00" length="49.58" width="3.70" shape="301.33,43.11 305.47,45.59 309.67,48.21 313.83,50.90 317.96,53.66 322.02,56.48 326.05,59.37 330.02,62.33 333.95,65.36 337.82,68.45 341.55,71.52"/>
    </edge>
    <edge id="c2a" from="n2" to="c2n1" priority="-1" spreadType="center" shape="342.84,70.19 346.68,73.36 350.58,76.47 354.53,79.51 358.53,82.49 362.58,85.40 366.68,88.24 370.82,91.02 375.01,93.73 379.24,96.36 383.52,98.93">
        <lane id="c2a_0" index="0" speed="50.00" length="49.57" width="3.70" shape="344.13,68.86 347.85,71.92 351.72,75.01 355.65,78.04 359.62,81.00 363.65,83.89 367.72,86.71 371.84,89.48 376.00,92.17 380.20,94.78 384.35,97.27"/>
        <lane id="c2a_1" index="1" speed="50.00" length="49.57" width="3.70" shape="341.78,71.71 345.51,74.80 349.44,77.93 353.41,80.98 357.44,83.98 361.51,86.91 365.64,89.77 369.80,92.56 374.02,95.29 378.28,97.94 382.45,100.44"/>
    </edge>
    <edge id="c2b" from="c2n1" to="c2n2" priority="-1" spreadType="center" shape="383.52,98.93 387.84,101.42 392.20,103.84 396.60,106.19 401.03,108.46 405.51,110.66 410.02,112.79 414.56,114.84 419.14,116.82 423.75,118.71 428.40,120.54 433.07,122.28">
        <lane id="c2b_0" index="0" speed="50.00" length="54.57" width="3.70" shape="384.57,97.40 388.75,99.81 393.08,102.22 397.46,104.55 401.86,106.81 406.31,108.99 410.80,111.11 415.31,113.15 419.86,115.12 424.44,116.99 429.06,118.81 433.58,120.50"/>
        <lane id="c2b_1" index="1" speed="50.00" length="54.57" width="3.70" shape="382.72,100.60 386.93,103.03 391.32,105.46 395.74,107.83 400.20,110.11 404.71,112.33 409.24,114.47 413.81,116.53 418.42,118.52 423.06,120.43 427.74,122.27 432.29,123.96"/>
    </edge>
    <edge id="c2c" from="c2n2" to="c2n3" priority="-1" spreadType="center" shape="433.07,122.28 437.77,123.95 442.49,125.54 447.25,127.05 452.02,128.48 456.82,129.83 461.65,131.10 466.49,132.29 471.35,133.40 476.23,134.43 481.12,135.37 486.04,136.24">
        <lane id="c2c_0" index="0" speed="50.00" length="54.57" width="3.70" shape="433.83,120.59 438.38,122.20 443.06,123.78 447.80,125.28 452.54,126.70 457.31,128.04 462.11,129.31 466.92,130.49 471.75,131.59 476.60,132.62 481.46,133.55 486.22,134.39"/>
        <lane id="c2c_1" index="1" speed="50.00" length="54.57" width="3.70" shape="432.59,124.07 437.16,125.70 441.92,127.30 446.70,128.82 451.50,130.26 456.33,131.62 461.19,132.89 466.06,134.09 470.95,135.21 475.86,136.24 480.78,137.19 485.58,138.04"/>
    </edge>
    <edge id="c2d" from="c2n3" to="c2n4" priority="-1" spreadType="center" shape="486.04,136.24 490.96,137.02 495.90,137.72 500.84,138.34 505.80,138.88 510.77,139.34 515.74,139.71 520.72,140.00 525.70,140.21 530.69,140.33 535.67,140.37">
        <lane id="c2d_0" index="0" speed="50.00" length="49.57" width="3.70" shape="486.47,134.44 491.23,135.19 496.14,135.89 501.06,136.50 505.99,137.04 510.92,137.50 515.86,137.86 520.81,138.15 525.76,138.36 530.72,138.48 535.54,138.52"/>
        <lane id="c2d_1" index="1" speed="50.00" length="49.57" width="3.70" shape="485.89,138.09 490.69,138.85 495.66,139.55 500.62,140.18 505.61,140.72 510.62,141.18 515.62,141.56 520.63,141.85 525.64,142.06 530.66,142.18 535.51,142.22"/>
    </edge>
    <edge id="c2e" from="c2n4" to="c2n5" priority="-1" spreadType="center" shape="535.67,140.37 540.66,140.33 545.64,140.21 550.63,140.00 555.60,139.71 560.58,139.34 565.54,138.88 570.50,138.34 575.45,137.72 580.39,137.02 585.31,136.24">
        <lane id="c2e_0" index="0" speed="50.00" length="49.58" width="3.70" shape="535.80,138.52 540.63,138.48 545.58,138.36 550.54,138.15 555.48,137.86 560.43,137.50 565.35,137.04 570.28,136.50 575.21,135.89 580.12,135.19 584.88,134.44"/>
        <lane id="c2e_1" index="1" speed="50.00" length="49.58" width="3.70" shape="535.83,142.22 540.69,142.18 545.70,142.06 550.72,141.85 555.72,141.56 560.73,141.18 565.73,140.72 570.72,140.18 575.69,139.55 580.66,138.85 585.46,138.09"/>
    </edge>
    <edge id="c2f" from="c2n5" to="c2n6" priority="-1" spreadType="center" shape="585.31,136.24 590.22,135.37 595.12,134.43 600.00,133.40 604.86,132.29 609.70,131.10 614.52,129.83 619.32,128.48 624.10,127.05 628.85,125.54 633.58,123.95 638.28,122.28">
        <lane id="c2f_0" index="0" speed="50.00" length="54.57" width="3.70" shape="585.13,134.39 589.88,133.55 594.75,132.62 599.60,131.59 604.43,130.49 609.24,129.31 614.03,128.05 618.80,126.70 623.55,125.28 628.28,123.78 632.98,122.20 637.52,120.59"/>
        <lane id="c2f_1" index="1" speed="50.00" length="54.57" width="3.70" shape="585.77,138.04 590.56,137.19 595.49,136.24 600.40,135.21 605.29,134.09 610.16,132.89 615.01,131.61 619.84,130.26 624.65,128.82 629.42,127.30 634.18,125.70 638.76,124.07"/>
    </edge>
    <edge id="c2g" from="c2n6" to="c2n7" priority="-1" spreadType="center" shape="638.28,122.28 642.95,120.54 647.59,118.71 652.20,116.82 656.78,114.84 661.33,112.79 665.84,110.66 670.31,108.46 674.75,106.19 679.15,103.84 683.51,101.42 687.83,98.93">
        <lane id="c2g_0" index="0" speed="50.00" length="54.57" width="3.70" shape="637.77,120.50 642.29,118.81 646.90,116.99 651.48,115.12 656.03,113.15 660.55,111.11 665.04,108.99 669.48,106.81 673.89,104.55 678.27,102.22 682.60,99.81 686.78,97.40"/>
        <lane id="c2g_1" index="1" speed="50.00" length="54.57" width="3.70" shape="639.06,123.96 643.61,122.27 648.28,120.43 652.92,118.52 657.53,116.53 662.11,114.47 666.64,112.33 671.14,110.11 675.61,107.83 680.03,105.46 684.42,103.03 688.63,100.60"/>
    </edge>
    <edge id="c2h" from="c2n7" to="n3" priority="-1" spreadType="center" shape="687.83,98.93 692.10,96.36 696.34,93.73 700.53,91.02 704.67,88.24 708.77,85.40 712.81,82.49 716.81,79.51 720.76,76.47 724.66,73.36 728.51,70.19">
        <lane id="c2h_0" index="0" speed="50.00" length="49.57" width="3.70" shape="687.00,97.27 691.14,94.78 695.35,92.17 699.51,89.48 703.63,86.71 707.70,83.89 711.72,81.00 715.69,78.04 719.62,75.01 723.50,71.92 727.22,68.86"/>
        <lane id="c2h_1" index="1" speed="50.00" length="49.57" width="3.70" shape="688.90,100.44 693.06,97.94 697.33,95.29 701.55,92.56 705.71,89.77 709.84,86.91 713.90,83.98 717.93,80.98 721.90,77.93 725.82,74.80 729.57,71.71"/>
    </edge>
    <edge id="c3a" from="n3" to="c3n1" priority="-1" spreadType="center" shape="728.51,70.19 732.36,67.01 736.25,63.90 740.20,60.86 744.20,57.88 748.25,54.97 752.35,52.13 756.49,49.35 760.68,46.65 764.91,44.01 769.19,41.45">
        <lane id="c3a_0" index="0" speed="50.00" length="49.57" width="3.70" shape="727.45,68.67 731.19,65.57 735.11,62.44 739.08,59.39 743.11,56.39 747.18,53.46 751.31,50.60 755.47,47.80 759.69,45.09 763.95,42.43 768.12,39.94"/>
        <lane id="c3a_1" index="1" speed="50.00" length="49.57" width="3.70" shape="729.80,71.52 733.53,68.45 737.39,65.36 741.32,62.33 745.29,59.37 749.32,56.48 753.39,53.66 757.51,50.90 761.67,48.21 765.87,45.59 770.02,43.11"/>
    </edge>
    <edge id="c3b" from="c3n1" to="c3n2" priority="-1" spreadType="center" shape="769.19,41.45 773.51,38.95 777.87,36.53 782.27,34.19 786.71,31.91 791.18,29.71 795.69,27.58 800.24,25.53 804.81,23.56 809.43,21.66 814.07,19.84 818.74,18.09">
        <lane id="c3b_0" index="0" speed="50.00" length="54.57" width="3.70" shape="768.39,39.78 772.60,37.34 776.99,34.90 781.41,32.55 785.88,30.26 790.38,28.04 794.91,25.90 799.49,23.84 804.09,21.86 808.74,19.94 813.41,18.11 817.96,16.41"/>
        <lane id="c3b_1" index="1" speed="50.00" length="54.57" width="3.70" shape="770.24,42.98 774.42,40.56 778.75,38.16 783.13,35.83 787.54,33.56 791.98,31.38 796.47,29.26 800.99,27.22 805.53,25.26 810.12,23.38 814.73,21.57 819.26,19.87"/>
    </edge>
    <edge id="c3c" from="c3n2" to="c3n3" priority="-1" spreadType="center" shape="818.74,18.09 823.44,16.43 828.17,14.84 832.92,13.33 837.70,11.90 842.50,10.55 847.32,9.28 852.16,8.09 857.02,6.98 861.90,5.95 866.80,5.00 871.71,4.13">
        <lane id="c3c_0" index="0" speed="50.00" length="54.57" width="3.70" shape="818.26,16.30 822.84,14.68 827.60,13.08 832.37,11.56 837.18,10.12 842.01,8.77 846.86,7.49 851.73,6.29 856.62,5.17 861.53,4.14 866.46,3.18 871.25,2.33"/>
        <lane id="c3c_1" index="1" speed="50.00" length="54.57" width="3.70" shape="819.49,19.79 824.04,18.18 828.74,16.60 833.47,15.10 838.22,13.68 842.99,12.33 847.78,11.07 852.59,9.89 857.42,8.79 862.27,7.76 867.14,6.82 871.89,5.98"/>
    </edge>
    <edge id="c3d" from="c3n3" to="n4" priority="-1" spreadType="center" shape="871.71,4.13 876.63,3.35 881.57,2.65 886.52,2.03 891.47,1.49 896.44,1.04 901.41,0.66 906.39,0.37 911.37,0.17 916.36,0.04 921.35,0.00">
        <lane id="c3d_0" index="0" speed="50.00" length="49.58" width="3.70" shape="871.56,2.28 876.36,1.52 881.33,0.82 886.30,0.19 891.29,-0.35 896.29,-0.80 901.29,-1.19 906.30,-1.48 911.31,-1.68 916.33,-1.81 921.19,-1.85"/>
        <lane id="c3d_1" index="1" speed="50.00" length="49.58" width="3.70" shape="872.14,5.93 876.90,5.18 881.81,4.48 886.74,3.87 891.65,3.33 896.59,2.88 901.53,2.51 906.48,2.22 911.43,2.02 916.39,1.89 921.22,1.85"/>
    </edge>
    <edge id="s0" from="n0" to="n1" priority="-1" spreadType="center">
        <lane id="s0_0" index="0" speed="50.00" length="149.85" width="3.70" shape="0.00,-1.85 149.85,-1.85"/>
        <lane id="s0_1" index="1" speed="50.00" length="149.85" width="3.70" shape="0.00,1.85 149.85,1.85"/>
    </edge>
    <edge id="s4" from="n4" to="n5" priority="-1" spreadType="center">
        <lane id="s4_0" index="0" speed="50.00" length="999.85" width="3.70" shape="921.50,-1.85 1921.35,-1.85"/>
        <lane id="s4_1" index="1" speed="50.00" length="999.85" width="3.70" shape="921.50,1.85 1921.35,1.85"/>
    </edge>

    <junction id="c1n1" type="priority" x="199.64" y="4.13" incLanes="c1a_0 c1a_1" intLanes=":c1n1_0_0 :c1n1_0_1" shape="199.13,7.80 200.42,0.51 200.08,0.45 198.92,7.76">
        <request index="0" response="00" foes="00" cont="0"/>
        <request index="1" response="00" foes="00" cont="0"/>
    </junction>
    <junction id="c1n2" type="priority" x="252.61" y="18.09" incLanes="c1b_0 c1b_1" intLanes=":c1n2_0_0 :c1n2_0_1" shape="251.44,21.60 254.04,14.67 253.71,14.55 251.24,21.53">
        <request index="0" response="00" foes="00" cont="0"/>
        <request index="1" response="00" foes="00" cont="0"/>
    </junction>
    <junction id="c1n3" type="priority" x="302.15" y="41.45" incLanes="c1c_0 c1c_1" intLanes=":c1n3_0_0 :c1n3_0_1" shape="300.38,44.70 304.17,38.35 303.88,38.18 300.17,44.58">
        <request index="0" response="00" foes="00" cont="0"/>
        <request index="1" response="00" foes="00" cont="0"/>
    </junction>
    <junction id="c2n1" type="priority" x="383.52" y="98.93" incLanes="c2a_0 c2a_1" intLanes=":c2n1_0_0 :c2n1_0_1" shape="381.80,102.21 385.49,95.80 385.30,95.68 381.49,102.03">
        <request index="0" response="00" foes="00" cont="0"/>
        <request index="1" response="00" foes="00" cont="0"/>
    </junction>
    <junction id="c2n2" type="priority" x="433.07" y="122.28" incLanes="c2b_0 c2b_1" intLanes=":c2n2_0_0 :c2n2_0_1" shape="431.97,125.81 434.44,118.84 434.23,118.76 431.64,125.70">
        <request index="0" response="00" foes="00" cont="0"/>
        <request index="1" response="00" foes="00" cont="0"/>
    </junction>
    <junction id="c2n3" type="priority" x="486.04" y="136.24" incLanes="c2c_0 c2c_1" intLanes=":c2n3_0_0 :c2n3_0_1" shape="485.60,139.92 486.76,132.61 486.54,132.57 485.26,139.86">
        <request index="0" response="00" foes="00" cont="0"/>
        <request index="1" response="00" foes="00" cont="0"/>
    </junction>
    <junction id="c2n4" type="priority" x="535.67" y="140.37" incLanes="c2d_0 c2d_1" intLanes=":c2n4_0_0 :c2n4_0_1" shape="535.84,144.07 535.78,136.67 535.56,136.67 535.50,144.07">
        <request index="0" response="00" foes="00" cont="0"/>
        <request index="1" response="00" foes="00" cont="0"/>
    </junction>
    <junction id="c2n5" type="priority" x="585.31" y="136.24" incLanes="c2e_0 c2e_1" intLanes=":c2n5_0_0 :c2n5_0_1" shape="586.10,139.86 584.80,132.57 584.59,132.61 585.75,139.92">
        <request index="0" response="00" foes="00" cont="0"/>
        <request index="1" response="00" foes="00" cont="0"/>
    </junction>
    <junction id="c2n6" type="priority" x="638.28" y="122.28" incLanes="c2f_0 c2f_1" intLanes=":c2n6_0_0 :c2n6_0_1" shape="639.71,125.70 637.12,118.76 636.91,118.84 639.38,125.81">
        <request index="0" response="00" foes="00" cont="0"/>
        <request index="1" response="00" foes="00" cont="0"/>
    </junction>
    <junction id="c2n7" type="priority" x="687.83" y="98.93" incLanes="c2g_0 c2g_1" intLanes=":c2n7_0_0 :c2n7_0_1" shape="689.86,102.03 686.04,95.69 685.86,95.79 689.56,102.21">
        <request index="0" response="00" foes="00" cont="0"/>
        <request index="1" response="00" foes="00" cont="0"/>
    </junction>
    <junction id="c3n1" type="priority" x="769.19" y="41.45" incLanes="c3a_0 c3a_1" intLanes=":c3n1_0_0 :c3n1_0_1" shape="771.17,44.58 767.46,38.17 767.17,38.35 770.96,44.70">
        <request index="0" response="00" foes="00" cont="0"/>
        <request index="1" response="00" foes="00" cont="0"/>
    </junction>
    <junction id="c3n2" type="priority" x="818.74" y="18.09" incLanes="c3b_0 c3b_1" intLanes=":c3n2_0_0 :c3n2_0_1" shape="820.11,21.53 817.64,14.55 817.31,14.67 819.91,21.60">
        <request index="0" response="00" foes="00" cont="0"/>
        <request index="1" response="00" foes="00" cont="0"/>
    </junction>
    <junction id="c3n3" type="priority" x="871.71" y="4.13" incLanes="c3c_0 c3c_1" intLanes=":c3n3_0_0 :c3n3_0_1" shape="872.43,7.76 871.27,0.45 870.92,0.51 872.22,7.80">
        <request index="0" response="00" foes="00" cont="0"/>
        <request index="1" response="00" foes="00" cont="0"/>
    </junction>
    <junction id="n0" type="dead_end" x="0.00" y="0.00" incLanes="" intLanes="" shape="0.00,3.70 0.00,-3.70"/>
    <junction id="n1" type="priority" x="150.00" y="0.00" incLanes="s0_0 s0_1" intLanes=":n1_0_0 :n1_0_1" shape="150.12,3.70 150.18,-3.70 149.85,-3.70 149.85,3.70">
        <request index="0" response="00" foes="00" cont="0"/>
        <request index="1" response="00" foes="00" cont="0"/>
    </junction>
    <junction id="n2" type="priority" x="342.84" y="70.19" incLanes="c1d_0 c1d_1" intLanes=":n2_0_0 :n2_0_1" shape="340.60,73.14 345.31,67.43 345.08,67.24 340.37,72.95">
        <request index="0" response="00" foes="00" cont="0"/>
        <request index="1" response="00" foes="00" cont="0"/>
    </junction>
    <junction id="n3" type="priority" x="728.51" y="70.19" incLanes="c2h_0 c2h_1" intLanes=":n3_0_0 :n3_0_1" shape="730.98,72.95 726.27,67.24 726.04,67.43 730.75,73.14">
        <request index="0" response="00" foes="00" cont="0"/>
        <request index="1" response="00" foes="00" cont="0"/>
    </junction>
    <junction id="n4" type="priority" x="921.35" y="0.00" incLanes="c3d_0 c3d_1" intLanes=":n4_0_0 :n4_0_1" shape="921.50,3.70 921.50,-3.70 921.17,-3.70 921.23,3.70">
        <request index="0" response="00" foes="00" cont="0"/>
        <request index="1" response="00" foes="00" cont="0"/>
    </junction>
    <junction id="n5" type="dead_end" x="1921.35" y="0.00" incLanes="s4_0 s4_1" intLanes="" shape="1921.35,-3.70 1921.35,3.70"/>

    <connection from="c1a" to="c1b" fromLane="0" toLane="0" via=":c1n1_0_0" dir="s" state="M"/>
    <connection from="c1a" to="c1b" fromLane="1" toLane="1" via=":c1n1_0_1" dir="s" state="M"/>
    <connection from="c1b" to="c1c" fromLane="0" toLane="0" via=":c1n2_0_0" dir="s" state="M"/>
    <connection from="c1b" to="c1c" fromLane="1" toLane="1" via=":c1n2_0_1" dir="s" state="M"/>
    <connection from="c1c" to="c1d" fromLane="0" toLane="0" via=":c1n3_0_0" dir="s" state="M"/>
    <connection from="c1c" to="c1d" fromLane="1" toLane="1" via=":c1n3_0_1" dir="s" state="M"/>
    <connection from="c1d" to="c2a" fromLane="0" toLane="0" via=":n2_0_0" dir="s" state="M"/>
    <connection from="c1d" to="c2a" fromLane="1" toLane="1" via=":n2_0_1" dir="s" state="M"/>
    <connection from="c2a" to="c2b" fromLane="0" toLane="0" via=":c2n1_0_0" dir="s" state="M"/>
    <connection from="c2a" to="c2b" fromLane="1" toLane="1" via=":c2n1_0_1" dir="s" state="M"/>
    <connection from="c2b" to="c2c" fromLane="0" toLane="0" via=":c2n2_0_0" dir="s" state="M"/>
    <connection from="c2b" to="c2c" fromLane="1" toLane="1" via=":c2n2_0_1" dir="s" state="M"/>
    <connection from="c2c" to="c2d" fromLane="0" toLane="0" via=":c2n3_0_0" dir="s" state="M"/>
    <connection from="c2c" to="c2d" fromLane="1" toLane="1" via=":c2n3_0_1" dir="s" state="M"/>
    <connection from="c2d" to="c2e" fromLane="0" toLane="0" via=":c2n4_0_0" dir="s" state="M"/>
    <connection from="c2d" to="c2e" fromLane="1" toLane="1" via=":c2n4_0_1" dir="s" state="M"/>
    <connection from="c2e" to="c2f" fromLane="0" toLane="0" via=":c2n5_0_0" dir="s" state="M"/>
    <connection from="c2e" to="c2f" fromLane="1" toLane="1" via=":c2n5_0_1" dir="s" state="M"/>
    <connection from="c2f" to="c2g" fromLane="0" toLane="0" via=":c2n6_0_0" dir="s" state="M"/>
    <connection from="c2f" to="c2g" fromLane="1" toLane="1" via=":c2n6_0_1" dir="s" state="M"/>
    <connection from="c2g" to="c2h" fromLane="0" toLane="0" via=":c2n7_0_0" dir="s" state="M"/>
    <connection from="c2g" to="c2h" fromLane="1" toLane="1" via=":c2n7_0_1" dir="s" state="M"/>
    <connection from="c2h" to="c3a" fromLane="0" toLane="0" via=":n3_0_0" dir="s" state="M"/>
    <connection from="c2h" to="c3a" fromLane="1" toLane="1" via=":n3_0_1" dir="s" state="M"/>
    <connection from="c3a" to="c3b" fromLane="0" toLane="0" via=":c3n1_0_0" dir="s" state="M"/>
    <connection from="c3a" to="c3b" fromLane="1" toLane="1" via=":c3n1_0_1" dir="s" state="M"/>
    <connection from="c3b" to="c3c" fromLane="0" toLane="0" via=":c3n2_0_0" dir="s" state="M"/>
    <connection from="c3b" to="c3c" fromLane="1" toLane="1" via=":c3n2_0_1" dir="s" state="M"/>
    <connection from="c3c" to="c3d" fromLane="0" toLane="0" via=":c3n3_0_0" dir="s" state="M"/>
    <connection from="c3c" to="c3d" fromLane="1" toLane="1" via=":c3n3_0_1" dir="s" state="M"/>
    <connection from="c3d" to="s4" fromLane="0" toLane="0" via=":n4_0_0" dir="s" state="M"/>
    <connection from="c3d" to="s4" fromLane="1" toLane="1" via=":n4_0_1" dir="s" state="M"/>
    <connection from="s0" to="c1a" fromLane="0" toLane="0" via=":n1_0_0" dir="s" state="M"/>
    <connection from="s0" to="c1a" fromLane="1" toLane="1" via=":n1_0_1" dir="s" state="M"/>

    <connection from=":c1n1_0" to="c1b" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":c1n1_0" to="c1b" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":c1n2_0" to="c1c" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":c1n2_0" to="c1c" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":c1n3_0" to="c1d" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":c1n3_0" to="c1d" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":c2n1_0" to="c2b" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":c2n1_0" to="c2b" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":c2n2_0" to="c2c" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":c2n2_0" to="c2c" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":c2n3_0" to="c2d" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":c2n3_0" to="c2d" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":c2n4_0" to="c2e" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":c2n4_0" to="c2e" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":c2n5_0" to="c2f" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":c2n5_0" to="c2f" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":c2n6_0" to="c2g" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":c2n6_0" to="c2g" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":c2n7_0" to="c2h" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":c2n7_0" to="c2h" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":c3n1_0" to="c3b" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":c3n1_0" to="c3b" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":c3n2_0" to="c3c" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":c3n2_0" to="c3c" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":c3n3_0" to="c3d" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":c3n3_0" to="c3d" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":n1_0" to="c1a" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":n1_0" to="c1a" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":n2_0" to="c2a" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":n2_0" to="c2a" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":n3_0" to="c3a" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":n3_0" to="c3a" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":n4_0" to="s4" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":n4_0" to="s4" fromLane="1" toLane="1" dir="s" state="M"/>

</net>
