//! Branch-free vector kernels for `exp`, `ln` and `pow` over `[f64; N]`.
//!
//! Each function is written once as straight-line `f64` code on one lane (plain arithmetic,
//! integer manipulation of the bits through `to_bits`/`from_bits`, polynomials, and selects
//! instead of branches) and applied to every lane by a loop that LLVM vectorises (SSE2 on the
//! default x86-64 target). Nothing uses `mul_add` or any other operation whose result depends on
//! the instruction set: every operation is a correctly rounded IEEE operation, so a lane's result
//! is the same whatever the width of the array, the position of the lane and the CPU (with or
//! without the AVX2 variant that [`exp`], [`ln`] and [`pow`] pick at run time).
//!
//! Methods and error bounds (ulp = unit in the last place; measured against glibc over 10^6
//! random arguments per range in the tests of this module, `random_accuracy_against_glibc`):
//!
//! * `ln_dd` / [`ln_1`]: `x = 2^k · z`, `z ∈ [√½, √2)` (subnormals rescaled by 2^52 first); `z`
//!   falls in one of 128 subintervals `j` (7 bits of the bit pattern), with a tabulated `1/c`
//!   of 32 significant bits and `ln c` in double-double (tables computed once with 60-digit
//!   decimal arithmetic). `r = z/c − 1` is formed exactly (a 21-bit head of `z` times `1/c` is
//!   exact, no FMA needed), `ln(1+r) = r + r²·Q(r)` with the Taylor polynomial to `r¹⁰`
//!   (`|r| < 2^-7`), and `k·ln 2 + ln c + r` summed in double-double: relative error of the
//!   double-double below ~2^-62 (the three subintervals around 1 use `c = 1`, so there is no
//!   cancellation near `x = 1`). Rounded to one `f64`: max 1 ulp from glibc (≤ 0.5 ulp +
//!   ε from the exact value).
//! * `exp_dd` / [`exp_1`]: `x = (128·m + j)·ln2/128 + r` (Cody–Waite with a two-part constant,
//!   the reduced argument kept in double-double, `|r| ≤ 2^-8.5`), `e^x = 2^m · 2^(j/128) · e^r`
//!   with `2^(j/128)` tabulated in double-double and `e^r − 1` to `r⁶/6!` (truncation < 2^-72),
//!   one final rounding; `2^m` applied as two exact multiplications `2^⌊m/2⌋ · 2^(m−⌊m/2⌋)` so
//!   that overflow, gradual underflow and underflow to 0 are rounded by the hardware. Max 1 ulp
//!   from glibc over `[-745, 710]` (≤ 1 ulp of a subnormal result: double rounding).
//! * [`pow_1`]: `|x|^y = exp(y · ln|x|)` with `ln|x|` in double-double, the product in
//!   double-double (Dekker's exact product, no FMA) and `exp_dd` of the double-double. Max
//!   1 ulp from glibc over the model's ranges (`x ∈ (0, 10^4]`, `y ∈ [−3, 3]`; negative `x`
//!   with integer `y`); max 2 ulp (one sample in 10^6 above 1 ulp) where `|y ln x|` is close to
//!   745 (results near overflow/underflow, where the relative error of `ln` is amplified by
//!   `|y ln x|`). The special cases follow C99 Annex F / glibc exactly (tested against
//!   `f64::powf` for every pair of special values): `pow(x, ±0) = 1` for every `x` (NaN too),
//!   `pow(1, y) = 1` for every `y` (NaN too), NaN otherwise propagates, `pow(±0, y)` = ±0 / ±∞
//!   (sign for odd integer `y`), `pow(x<0, non-integer y) = NaN`, `pow(x<0, integer y) =
//!   ±|x|^y`, `pow(−1, ±∞) = 1`, `pow(x, ±∞)` and `pow(±∞, y)` as IEEE, overflow to ±∞ and
//!   underflow to ±0 or subnormals.
//! * [`exp_1`] of NaN is NaN, of +∞ is +∞, of −∞ is +0; [`ln_1`] of 0 is −∞, of negative `x` or
//!   NaN is NaN, of +∞ is +∞.
//!
//! `sin`, `cos`, `acos`, `atan` have no vector kernel (the model calls them a few times per
//! month, not per cohort); [`crate::Vector`] calls the C library per lane for those, which is
//! still one kernel for every lane.

#![allow(clippy::needless_range_loop, clippy::excessive_precision, clippy::approx_constant)] // tables are data
#![allow(clippy::neg_cmp_op_on_partial_ord)] // `!(a <= b)` is true for NaN on purpose

const SHIFT: f64 = 6755399441055744.0; // 1.5 · 2^52: adding it rounds to an integer
const TWO52: f64 = 4503599627370496.0;
const TWO53: f64 = 9007199254740992.0;
const LN2_HI: f64 = 6.93147180369123816490e-01; // 32 significant bits: n·LN2_HI is exact
const LN2_LO: f64 = 1.90821492927058770002e-10;
const SPLIT: f64 = 134217729.0; // 2^27 + 1 (Veltkamp)
const SQRT_HALF_BITS: u64 = 0x3fe6a09e667f3bcd;
const INV_LN2_128: f64 = 184.6649652337873; // 128 / ln 2
const LN2_HI_128: f64 = LN2_HI / 128.0;
const LN2_LO_128: f64 = LN2_LO / 128.0;

/// `(1/c, ln c hi, ln c lo)` for the 128 subintervals of `[√½, √2)` (bit patterns `SQRT_HALF_BITS + j·2^45`);
/// `1/c` has 32 significant bits (so `zhi · (1/c)` is exact for a 21-bit `zhi`), `ln c = −ln(1/c)` to ~2^-106.
/// The three subintervals around 1 (j = 73, 74, 75: `z ∈ [0.9923, 1.0078)`) use `c = 1`, so that
/// `ln z = ln(1 + r)` carries no cancellation between `ln c` and `r` near `z = 1`.
static LN_TABLE: [(f64, f64, f64); 128] = [
    (1.4103180724196136, -0.34381526222631714, -2.4765940965215732e-17),
    (1.4025911204516888, -0.3383213263232835, 1.2257773917711933e-17),
    (1.394948377739638, -0.33285740938405894, -2.390040533816063e-17),
    (1.3873884743079543, -0.3274231845307474, 5.9715096427995465e-18),
    (1.3799100704491138, -0.3220183307044732, 1.3427476747947563e-17),
    (1.3725118557922542, -0.31664253246424356, 2.3850785551289027e-17),
    (1.3651925474405289, -0.31129547908483274, -1.3577366625705007e-17),
    (1.357950889505446, -0.3059768646426992, 1.8156370173633994e-17),
    (1.3507856531068683, -0.30068638843857254, 1.8595758900932762e-17),
    (1.3436956340447068, -0.29542375369003887, 4.017277551130644e-19),
    (1.3366796551272273, -0.29018866965594636, -2.0325113074900403e-17),
    (1.3297365624457598, -0.28498084926549305, -1.449330460448958e-17),
    (1.3228652253746986, -0.27980000947859, 2.3468460214749434e-17),
    (1.3160645379684865, -0.27464587271014274, 1.1223964243371589e-17),
    (1.3093334157019854, -0.2695181647329561, 1.5860890396146768e-17),
    (1.30267079686746, -0.2644166160811926, 1.3498479604989955e-17),
    (1.2960756411775947, -0.25934096133307516, 2.6515248786758126e-17),
    (1.28954692883417, -0.25429093872410086, -1.3059767358820351e-17),
    (1.2830836605280638, -0.24926629046635834, 1.0296745945977806e-17),
    (1.276684857904911, -0.2442667634346084, 7.925883178715903e-18),
    (1.2703495607711375, -0.23929210729930944, 8.44043278571271e-18),
    (1.264076828956604, -0.2343420762798669, -6.015625681725063e-18),
    (1.257865739054978, -0.2294164268711905, 1.0441486003416816e-17),
    (1.251715388149023, -0.22451492107592355, 3.893294146530531e-18),
    (1.2456248886883259, -0.21963732262281147, 1.2525609748785131e-17),
    (1.2395933717489243, -0.21478339982852232, -6.9129010325287325e-18),
    (1.2336199842393398, -0.20995292363032447, 6.614086244767529e-18),
    (1.2277038902975619, -0.20514566896852307, -1.3754962666548217e-17),
    (1.2218442694284022, -0.20036141353539183, -7.43961754897033e-18),
    (1.216040316503495, -0.19559993801368128, -8.278537481872766e-18),
    (1.2102912426926196, -0.1908610270860904, -9.683595701261762e-18),
    (1.2045962726697326, -0.18614446737542148, -4.590493974532722e-18),
    (1.1989546464756131, -0.18145004920452434, 7.638610263970001e-20),
    (1.193365618120879, -0.17677756566977784, 1.5718322915703002e-18),
    (1.1878284555859864, -0.1721268128592145, 7.93605766832563e-18),
    (1.1823424398899078, -0.167497589284219, -2.1700159888770015e-19),
    (1.1769068660214543, -0.16288969687329213, 1.900716596864838e-19),
    (1.1715210410766304, -0.15830293960393382, 9.796008954014167e-18),
    (1.1661842856556177, -0.1537371248871591, -1.1191458301346431e-17),
    (1.1608959315344691, -0.1491920617769103, -1.3627258276358091e-17),
    (1.1556553239934146, -0.14466756315541504, -8.227675355553746e-18),
    (1.150461819022894, -0.1401634435218232, -2.7888516325336106e-18),
    (1.1453147837892175, -0.13567951956245908, -4.718213545187547e-18),
    (1.140213598497212, -0.13121561195819825, -4.843491967632602e-18),
    (1.1351576521992683, -0.12677154190366408, 4.745925012878746e-18),
    (1.1301463465206325, -0.12234713453377788, -5.665607751833095e-18),
    (1.125179092399776, -0.11794221623072888, -5.977201734069582e-18),
    (1.1202553119510412, -0.11355661642787547, -6.582559607951053e-18),
    (1.1153744361363351, -0.10919016570075167, -1.8825691488974577e-18),
    (1.1105359075590968, -0.10484269841680369, 4.566494022512358e-18),
    (1.1057391767390072, -0.10051404955561581, -1.7549073783067576e-18),
    (1.100983704905957, -0.09620405736394884, 4.3349776365535775e-18),
    (1.0962689616717398, -0.09191256140460066, 4.019342062237722e-18),
    (1.0915944264270365, -0.0876394039641822, -5.795433651557353e-18),
    (1.0869595864787698, -0.0833844284955443, -5.5295168765689455e-18),
    (1.082363938447088, -0.07914748102887219, -4.969982020704903e-18),
    (1.0778069873340428, -0.07492840945601746, -1.6219366369424576e-18),
    (1.0732882469892502, -0.0707270640952978, 4.456381172249486e-18),
    (1.0688072382472456, -0.06654329608948059, -3.291023832711635e-19),
    (1.0643634907901287, -0.06237695926079623, -9.17065730469405e-21),
    (1.0599565412849188, -0.05822790849569003, -2.7333076427230705e-18),
    (1.055585934780538, -0.05409600117453485, 5.147193740179926e-19),
    (1.0512512237764895, -0.04998109641990988, 1.5398666713405262e-18),
    (1.0469519677571952, -0.045883054768434496, -2.83913473002524e-18),
    (1.042687733657658, -0.041801738725472146, 2.8273836058998766e-19),
    (1.038458094932139, -0.037737011986075486, 1.2725528376729734e-18),
    (1.0342626324854791, -0.03368874043560544, -3.0314121059350615e-18),
    (1.0301009337417781, -0.029656791364509917, -9.493554171649289e-19),
    (1.0259725926443934, -0.02564103356955539, -2.9230294573070865e-19),
    (1.0218772096559405, -0.021641337455580494, -6.687074139538624e-19),
    (1.017814391758293, -0.017657575137759004, 1.618600111639184e-18),
    (1.0137837524525821, -0.013689620544360126, -2.9122251795637917e-19),
    (1.0097849103622139, -0.009737348136547386, 7.478474841097367e-19),
    (1.0, 0.0, 0.0),
    (1.0, 0.0, 0.0),
    (1.0, 0.0, 0.0),
    (0.9882694273255765, 0.011799918687836626, -8.418276814076284e-20),
    (0.980697603430599, 0.01949112032030509, 1.7054301632920247e-18),
    (0.9732409233693033, 0.027123618639038387, 1.0924540241689897e-18),
    (0.965896780602634, 0.03469830285696684, -2.6035166657143603e-18),
    (0.9586626465898007, 0.042216042222343035, 1.6155526335389304e-18),
    (0.9515360677614808, 0.04967768675155351, -2.876180253922856e-18),
    (0.9445146634243429, 0.05708406709560856, -2.089031641220564e-18),
    (0.9375961220357567, 0.06443599622195613, -5.192051661202139e-19),
    (0.9307781998068094, 0.07173426874919255, -1.6048290268472466e-18),
    (0.9240587179083377, 0.07897966183966498, 3.014720563773376e-18),
    (0.9174355589784682, 0.08617293696584738, 4.839363897473337e-18),
    (0.9109066671226174, 0.09331483798862589, -1.3788339909971464e-18),
    (0.9044700437225401, 0.10040609385218704, 6.098519082394918e-18),
    (0.8981237467378378, 0.10744741757046118, -4.0260795572350015e-18),
    (0.8918658876791596, 0.11443950784131357, 8.617089945672013e-19),
    (0.8856946313753724, 0.12138304763312167, -3.513728035264772e-18),
    (0.8796081917826086, 0.12827870726780707, -7.566983541442987e-18),
    (0.8736048326827586, 0.13512714208972035, -1.1980068607864807e-17),
    (0.8676828644238412, 0.1419289946503201, -1.2877795148732928e-17),
    (0.8618406427558511, 0.1486848946016076, 5.9638439161656746e-18),
    (0.8560765678994358, 0.1553954583600225, 2.9042704507861145e-18),
    (0.850389082217589, 0.1620612904451033, 4.3446553189969714e-18),
    (0.8447766692843288, 0.1686829832624288, -3.840697263299093e-18),
    (0.8392378524877131, 0.1752611174743321, 1.949938430134958e-18),
    (0.833771193632856, 0.18179626242577498, -9.974390858681224e-19),
    (0.828375291544944, 0.18828897662578445, 2.2123965208463798e-18),
    (0.8230487816035748, 0.19473980715328337, 4.417720937825415e-18),
    (0.8177903336472809, 0.20114929106852764, -3.617787860725182e-18),
    (0.8125986515078694, 0.20751795490826644, 6.3490041518938425e-18),
    (0.8074724713806063, 0.2138463156359704, -1.2964929106347772e-17),
    (0.8024105618242174, 0.22013487962914396, -1.269531869226012e-17),
    (0.7974117211997509, 0.22638414487059197, 4.241096291257312e-18),
    (0.7924747783690691, 0.23259459913894576, 1.3818141538751345e-17),
    (0.7875985908322036, 0.23876672141099214, -7.499194788987831e-18),
    (0.782782043563202, 0.24490098245197628, 8.254134263530746e-18),
    (0.7780240494757891, 0.250997843358901, 6.1826092226375624e-18),
    (0.7733235470950603, 0.25705775768841793, -2.2073529195565535e-17),
    (0.7686795005574822, 0.26308117065860903, 1.5875132219870276e-17),
    (0.7640908989124, 0.2690685192588625, -8.77611603080052e-18),
    (0.7595567549578846, 0.2750202329997213, 2.424147957156961e-17),
    (0.7550761054735631, 0.2809367328615485, 5.383833725688657e-19),
    (0.750648008659482, 0.2868184339489205, -8.996120450142976e-18),
    (0.7462715457659215, 0.29266574264397877, 2.5309864996180096e-17),
    (0.7419458187650889, 0.2984790590131106, 2.1610960662823416e-17),
    (0.7376699505839497, 0.304258775845957, 1.4881803869272647e-18),
    (0.7334430839400738, 0.31000527958348534, -5.760624496812447e-18),
    (0.7292643815744668, 0.31571894938047174, -8.041117284558758e-18),
    (0.7251330246217549, 0.3214001587213659, -2.480759786399502e-17),
    (0.7210482130758464, 0.32704927420215246, 1.7037339843984498e-17),
    (0.7170091648586094, 0.3326666562346279, 1.0322286021390715e-17),
    (0.7130151151213795, 0.3382526594638207, -2.781269085639127e-19),
    (0.7090653160121292, 0.34380763255759295, 3.1581268208785894e-18),
];

/// `2^(j/128)` as a double-double `(hi, lo)`.
static EXP_TABLE: [(f64, f64); 128] = [
    (1.0, 0.0),
    (1.0054299011128027, 9.499186535455032e-17),
    (1.0108892860517005, -1.5234778603368577e-17),
    (1.016378314910953, -5.77217007319966e-17),
    (1.0218971486541166, 5.109225028973444e-17),
    (1.0274459491187637, -4.9560741746453704e-17),
    (1.0330248790212284, 7.600838874027088e-18),
    (1.0386341019613787, 5.996273788852511e-17),
    (1.0442737824274138, 8.551889705537965e-17),
    (1.0499440858006872, 5.592937848127003e-17),
    (1.0556451783605572, 1.759325738772092e-18),
    (1.061377227289262, -1.1973537085365658e-17),
    (1.0671404006768237, -7.899853966841582e-17),
    (1.0729348675259756, -3.839668843358824e-18),
    (1.0787607977571199, -6.656660436056593e-17),
    (1.0846183622133092, 3.166152845816346e-17),
    (1.0905077326652577, -3.046782079812471e-17),
    (1.0964290818163769, -5.919933484449316e-17),
    (1.102382583307841, 5.2660368715706944e-17),
    (1.1083684117236787, -8.786813845180527e-17),
    (1.1143867425958924, 1.0410278456845571e-16),
    (1.1204377524096067, -6.201085906554179e-17),
    (1.1265216186082418, 5.165856758795457e-17),
    (1.1326385195987192, 3.237356166738e-17),
    (1.1387886347566916, 8.912812676025408e-17),
    (1.1449721444318042, 4.6412898921700107e-17),
    (1.1511892299529827, 3.250710218863827e-17),
    (1.1574400736337511, -9.1238712311344e-17),
    (1.1637248587775775, 3.8292048369240935e-17),
    (1.1700437696832502, -1.8477442017900047e-18),
    (1.1763969916502812, 5.554203254218079e-17),
    (1.182784710984341, 1.542975430079076e-17),
    (1.189207115002721, 3.982015231465646e-17),
    (1.1956643920398273, 4.6166036704814814e-17),
    (1.202156731452703, 6.644981499252301e-17),
    (1.2086843236265816, -4.746725945228984e-17),
    (1.215247359980469, -7.712630692681488e-17),
    (1.2218460329727576, -1.0611021211402691e-16),
    (1.22848053610687, -1.89878163130253e-17),
    (1.2351510639369334, -1.0755244344307841e-16),
    (1.241857812073484, 4.658027591836937e-17),
    (1.2486009771892048, -8.261810999021964e-17),
    (1.255380757024691, -6.7113898212968784e-18),
    (1.2621973503942507, -3.0844648874738465e-17),
    (1.2690509571917332, 2.667932131342186e-18),
    (1.275941778396392, 9.91543024421429e-17),
    (1.2828700160787783, 1.713594918243561e-17),
    (1.2898358734066657, 8.949257530897592e-17),
    (1.2968395546510096, 2.5382502794888315e-17),
    (1.3038812651919358, 8.647675598267871e-17),
    (1.3109612115247644, -7.181536135519454e-17),
    (1.318079601266064, -5.4579558271491535e-17),
    (1.3252366431597413, -2.8587312100388614e-17),
    (1.3324325470831615, -5.101586630916744e-17),
    (1.339667524053303, 8.927282594831732e-17),
    (1.3469417862329458, 3.224065101254679e-17),
    (1.3542555469368927, 7.70094837980299e-17),
    (1.3616090206382248, 1.533787661270668e-18),
    (1.3690024229745905, 9.593797919118849e-17),
    (1.3764359707545302, -6.898588935871801e-17),
    (1.383909881963832, -6.770511658794786e-17),
    (1.3914243757719262, -4.9061748652889893e-17),
    (1.3989796725383112, -9.614213209051323e-17),
    (1.4065759938190154, 7.034914812136422e-18),
    (1.4142135623730951, -9.667293313452913e-17),
    (1.4218926021691656, -1.6077828915890244e-17),
    (1.42961333839197, -1.2031642489053655e-17),
    (1.4373759974489824, -4.2040340164675566e-17),
    (1.4451808069770467, -3.0237581349939873e-17),
    (1.4530279958490526, -5.779948609396106e-17),
    (1.460917794180647, -5.600377186075216e-17),
    (1.4688504333369818, 8.465882756533628e-17),
    (1.4768261459394993, -3.483994556892796e-17),
    (1.4848451658727524, 1.0780086764407481e-16),
    (1.4929077282912648, 1.4192920154284036e-17),
    (1.5010140696264256, -6.413767275790235e-17),
    (1.5091644275934228, -1.016455327754295e-16),
    (1.5173590411982147, -4.308699472043341e-17),
    (1.5255981507445384, -1.1024941712342561e-16),
    (1.533881997840956, 8.875226844438446e-17),
    (1.5422108254079407, 7.949834809697621e-17),
    (1.550584877685, -1.4600706590689385e-17),
    (1.559004400237837, 3.7812070533575275e-17),
    (1.567469639965553, -1.0352061768849722e-16),
    (1.5759808451078865, -1.0136916471278304e-17),
    (1.5845382652524937, -1.9337717034585703e-17),
    (1.593142151342267, -1.0094406542311964e-16),
    (1.6017927556826934, -6.054917453527784e-17),
    (1.6104903319492543, 2.4707192569797888e-17),
    (1.6192351351948637, 2.0941334154229092e-17),
    (1.6280274218573478, -6.712955084707084e-17),
    (1.6368674497669644, 7.698325071319876e-17),
    (1.645755478153965, -1.0125679913674773e-16),
    (1.6546917676561943, 9.643294303196029e-17),
    (1.6636765803267364, 5.8909926967131e-17),
    (1.6727101796415966, -5.476715964599563e-17),
    (1.681792830507429, 8.199010020581497e-17),
    (1.6909247992693053, -9.66967147439488e-17),
    (1.7001063537185235, -8.0237193703977e-18),
    (1.709337763100463, -9.868779456632931e-17),
    (1.718619298122478, -1.851380418263111e-17),
    (1.7279512309618377, -1.0750981861204642e-16),
    (1.7373338352737062, 3.164389299292957e-17),
    (1.746767386199169, -1.0752290483507515e-16),
    (1.7562521603732995, 2.960140695448873e-17),
    (1.7657884359332727, 9.461315018083268e-17),
    (1.7753764925265212, 6.429731796556572e-17),
    (1.785016611318935, 1.5330400121031314e-17),
    (1.7947090750031072, 1.8227458427912087e-17),
    (1.804454167806624, -5.177222408793318e-17),
    (1.8142521755003989, -9.969531538920349e-17),
    (1.8241033854070534, -1.0159627862277083e-16),
    (1.8340080864093424, 3.283107224245627e-17),
    (1.843966568958626, -5.939742026949965e-17),
    (1.8539791250833855, 9.761887490727594e-17),
    (1.864046048397789, 6.540912680620572e-17),
    (1.8741676341103, -6.122763413004143e-17),
    (1.8843441790323345, -8.226593125533711e-17),
    (1.8945759815869656, 3.4034035352165297e-17),
    (1.9048633418176741, 6.533857514718279e-17),
    (1.9152065613971474, -1.0619946056195963e-16),
    (1.925605943636125, -9.914963769693741e-17),
    (1.9360617934922943, 1.0332385960676326e-16),
    (1.9465744175792332, 6.811022349533877e-17),
    (1.9571441241754002, 8.960767791036668e-17),
    (1.9677712232331759, -1.0314928011531132e-16),
    (1.978456026387951, 4.0388753109278167e-17),
    (1.9891988469672663, 8.2051326383692e-18),
];


#[inline(always)]
fn sel(c: bool, a: f64, b: f64) -> f64 {
    if c {
        a
    } else {
        b
    }
}

/// `a + b = s + e` exactly, if `|a| ≥ |b|` (or `a = 0`).
#[inline(always)]
fn fast_two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    (s, b - (s - a))
}

/// `a + b = s + e` exactly (Knuth).
#[inline(always)]
fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

#[inline(always)]
fn split(a: f64) -> (f64, f64) {
    let c = SPLIT * a;
    let h = c - (c - a);
    (h, a - h)
}

/// `a · b = p + e` exactly (Dekker, without FMA; |a|, |b| < 2^996, no underflow).
#[inline(always)]
fn two_prod(a: f64, b: f64) -> (f64, f64) {
    let p = a * b;
    let (ah, al) = split(a);
    let (bh, bl) = split(b);
    (p, ((ah * bh - p) + ah * bl + al * bh) + al * bl)
}

/// `e^(hi + lo)` for a double-double exponent (`|lo| ≤ ulp(hi)`); see the module docs.
#[inline(always)]
fn exp_dd(hi: f64, lo: f64) -> f64 {
    let over = hi > 711.0;
    let under = hi < -750.0;
    let h = sel(over, 711.0, sel(under, -750.0, hi)); // NaN stays NaN
    let l = sel(over | under, 0.0, lo);
    // h = k·ln2/128 + r, k = 128·m + j
    let kk = h * INV_LN2_128 + SHIFT;
    let kf = kk - SHIFT;
    let k = kk.to_bits().wrapping_sub(SHIFT.to_bits()); // k as two's complement
    let j = (k & 127) as usize;
    let m = (k.wrapping_add(1 << 20) >> 7).wrapping_sub(1 << 13); // ⌊k / 128⌋
    let rh = h - kf * LN2_HI_128; // exact
    let (a, ae) = two_sum(rh, -(kf * LN2_LO_128));
    let (r, rl) = fast_two_sum(a, ae + l);
    // e^r − 1 − r to r⁶/6! (|r| ≤ 2^-8.5: truncation < 2^-72)
    let r2 = r * r;
    let q = r2 * ((0.5 + r * 0.16666666666666666) + r2 * ((0.041666666666666664 + r * 0.008333333333333333) + r2 * 0.001388888888888889));
    let (th, tl) = EXP_TABLE[j];
    let v = th + (tl + th * (r + (q + rl * (1.0 + r))));
    // 2^m as 2^m1 · 2^m2, both normal for m ∈ [-1083, 1026]
    let m1 = (m.wrapping_add(2048) >> 1).wrapping_sub(1024);
    let m2 = m.wrapping_sub(m1);
    let s1 = f64::from_bits(m1.wrapping_add(1023) << 52);
    let s2 = f64::from_bits(m2.wrapping_add(1023) << 52);
    (v * s1) * s2
}

/// `ln x` as a double-double `(hi, lo)`, relative error < ~2^-64, for finite `x > 0` (other
/// arguments give unspecified values: the callers select the special cases).
#[inline(always)]
fn ln_dd(x: f64) -> (f64, f64) {
    let sub = x < f64::MIN_POSITIVE;
    let xs = sel(sub, x * TWO52, x);
    let ix = xs.to_bits();
    // x = 2^k · z, z ∈ [√½, √2), in subinterval j of 128
    let tmp = ix.wrapping_sub(SQRT_HALF_BITS).wrapping_add(1 << 63);
    let k = (tmp >> 52).wrapping_sub(2048);
    let j = ((tmp >> 45) & 127) as usize;
    let iz = ix.wrapping_sub(k << 52);
    let kf = f64::from_bits(SHIFT.to_bits().wrapping_add(k)) - SHIFT;
    let e = kf - sel(sub, 52.0, 0.0);
    let (invc, logc_hi, logc_lo) = LN_TABLE[j];
    // z · (1/c) = 1 + rhi + rlo exactly but for the rounding of rlo (< 2^-73)
    let z = f64::from_bits(iz);
    let zhi = f64::from_bits(iz & !0xffff_ffff); // 21 significant bits
    let zlo = z - zhi;
    let rhi = zhi * invc - 1.0; // exact
    let rlo = zlo * invc;
    let r = rhi + rlo;
    // ln(1 + r) − r to r¹⁰ (|r| < 2^-7: truncation < 2^-80)
    let r2 = r * r;
    let r4 = r2 * r2;
    let q = ((-0.5 + r * 0.3333333333333333) + r2 * (-0.25 + r * 0.2))
        + r4 * (((-0.16666666666666666 + r * 0.14285714285714285) + r2 * (-0.125 + r * 0.1111111111111111)) + r4 * -0.1);
    let p = r2 * q;
    let (s1, e1) = fast_two_sum(e * LN2_HI, logc_hi);
    let (s2, e2) = two_sum(s1, rhi);
    let lo = (e1 + e2) + ((rlo + e * LN2_LO) + (logc_lo + p));
    fast_two_sum(s2, lo)
}

/// `e^x` on one lane (see the module docs).
#[inline(always)]
pub fn exp_1(x: f64) -> f64 {
    exp_dd(x, 0.0)
}

/// `ln x` on one lane (see the module docs).
#[inline(always)]
pub fn ln_1(x: f64) -> f64 {
    let (h, _) = ln_dd(x);
    let r = sel(x == f64::INFINITY, x, h);
    let r = sel(x == 0.0, f64::NEG_INFINITY, r);
    sel((x < 0.0) | x.is_nan(), f64::NAN, r)
}

/// `x^y` on one lane (see the module docs).
#[inline(always)]
pub fn pow_1(x: f64, y: f64) -> f64 {
    let ax = x.abs();
    let (lh, ll) = ln_dd(ax);
    let (p, pe) = two_prod(y, lh);
    let (ph, pl) = fast_two_sum(p, pe + y * ll);
    // |y ln x| > 1000: the result is 0 or ∞ and the Dekker product may have overflowed to NaN
    let far = !(p.abs() <= 1000.0);
    let r = exp_dd(sel(far, p, ph), sel(far, 0.0, pl));
    // y integer? odd?
    let ay = y.abs();
    let big = ay >= TWO52;
    let is_int = big | ((ay + TWO52) - TWO52 == ay);
    let half = 0.5 * ay;
    let odd = is_int & (ay < TWO53) & ((half + TWO52) - TWO52 != half);
    let neg = (x.to_bits() >> 63) != 0;
    let ypos = y > 0.0;
    let r = sel(ax == 0.0, sel(ypos, 0.0, f64::INFINITY), r);
    let r = sel(ax == f64::INFINITY, sel(ypos, f64::INFINITY, 0.0), r);
    let r = sel(ay == f64::INFINITY, sel((ax > 1.0) == ypos, f64::INFINITY, 0.0), r);
    let r = sel(ax == 1.0, 1.0, r); // |±1|^y = 1 exactly (y = ±∞ and huge y included)
    let r = sel(neg & odd, -r, r);
    let r = sel((x < 0.0) & (x > f64::NEG_INFINITY) & !is_int, f64::NAN, r);
    let r = sel(x.is_nan() | y.is_nan(), x + y, r);
    sel((y == 0.0) | (x == 1.0), 1.0, r)
}

#[inline(always)]
fn exp_n<const N: usize>(x: &[f64; N]) -> [f64; N] {
    let mut r = [0.0; N];
    for i in 0..N {
        r[i] = exp_1(x[i]);
    }
    r
}

#[inline(always)]
fn ln_n<const N: usize>(x: &[f64; N]) -> [f64; N] {
    let mut r = [0.0; N];
    for i in 0..N {
        r[i] = ln_1(x[i]);
    }
    r
}

#[inline(always)]
fn pow_n<const N: usize>(x: &[f64; N], y: &[f64; N]) -> [f64; N] {
    let mut r = [0.0; N];
    for i in 0..N {
        r[i] = pow_1(x[i], y[i]);
    }
    r
}

/// Compiled variants of the lane loops: the portable one (the default target's instruction set)
/// and, on x86-64, one for AVX2 chosen at run time. Both compute the same bits (no FMA
/// contraction: Rust never fuses `a * b + c`).
mod variants {
    use super::*;

    #[inline(never)]
    pub fn exp_portable<const N: usize>(x: &[f64; N]) -> [f64; N] {
        exp_n(x)
    }
    #[inline(never)]
    pub fn ln_portable<const N: usize>(x: &[f64; N]) -> [f64; N] {
        ln_n(x)
    }
    #[inline(never)]
    pub fn pow_portable<const N: usize>(x: &[f64; N], y: &[f64; N]) -> [f64; N] {
        pow_n(x, y)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    pub unsafe fn exp_avx2<const N: usize>(x: &[f64; N]) -> [f64; N] {
        exp_n(x)
    }
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    pub unsafe fn ln_avx2<const N: usize>(x: &[f64; N]) -> [f64; N] {
        ln_n(x)
    }
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    pub unsafe fn pow_avx2<const N: usize>(x: &[f64; N], y: &[f64; N]) -> [f64; N] {
        pow_n(x, y)
    }
}

/// Whether the AVX2 variants are used (x86-64 CPUs with AVX2; the result is the same).
#[inline(always)]
pub fn uses_avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// `e^x` lane-wise.
#[inline]
pub fn exp<const N: usize>(x: &[f64; N]) -> [f64; N] {
    #[cfg(target_arch = "x86_64")]
    if uses_avx2() {
        // SAFETY: the CPU has AVX2 (checked above).
        return unsafe { variants::exp_avx2(x) };
    }
    variants::exp_portable(x)
}

/// `ln x` lane-wise.
#[inline]
pub fn ln<const N: usize>(x: &[f64; N]) -> [f64; N] {
    #[cfg(target_arch = "x86_64")]
    if uses_avx2() {
        // SAFETY: the CPU has AVX2 (checked above).
        return unsafe { variants::ln_avx2(x) };
    }
    variants::ln_portable(x)
}

/// `x^y` lane-wise, C `pow` semantics.
#[inline]
pub fn pow<const N: usize>(x: &[f64; N], y: &[f64; N]) -> [f64; N] {
    #[cfg(target_arch = "x86_64")]
    if uses_avx2() {
        // SAFETY: the CPU has AVX2 (checked above).
        return unsafe { variants::pow_avx2(x, y) };
    }
    variants::pow_portable(x, y)
}

/// The portable variants only (for tests and benchmarks of the dispatch).
pub mod portable {
    pub use super::variants::{exp_portable as exp, ln_portable as ln, pow_portable as pow};
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Distance in ulps between two finite values (or 0 if both are the same NaN/inf class).
    fn ulps(a: f64, b: f64) -> u64 {
        if a.is_nan() && b.is_nan() {
            return 0;
        }
        if a == b {
            return 0;
        }
        let key = |x: f64| {
            let i = x.to_bits() as i64;
            if i < 0 {
                i64::MIN.wrapping_sub(i)
            } else {
                i
            }
        };
        key(a).wrapping_sub(key(b)).unsigned_abs()
    }

    fn same_class_and_value(a: f64, b: f64) -> bool {
        (a.is_nan() && b.is_nan()) || a.to_bits() == b.to_bits()
    }

    fn rng(seed: &mut u64) -> f64 {
        *seed = seed.wrapping_add(0x9E3779B97F4A7C15);
        let mut z = *seed;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58476D1CE4E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D049BB133111EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }

    const SPECIALS: [f64; 24] = [
        0.0,
        -0.0,
        1.0,
        -1.0,
        0.5,
        -0.5,
        2.0,
        -2.0,
        3.0,
        -3.0,
        2.5,
        -2.5,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NAN,
        f64::MIN_POSITIVE,
        5e-324,
        -5e-324,
        f64::MAX,
        -f64::MAX,
        1e-310,
        1.0 + f64::EPSILON,
        1.0 - f64::EPSILON / 2.0,
        9007199254740993.0,
    ];

    #[test]
    fn pow_special_cases_equal_glibc() {
        let mut ys = SPECIALS.to_vec();
        ys.extend([9007199254740992.0, 4503599627370497.0, -4503599627370497.0, 1e300, -1e300, 0.1, -0.1, 1e-300, 1075.0, -1075.0, 1024.0]);
        let mut xs = SPECIALS.to_vec();
        xs.extend([10.0, -10.0, 0.1, 1e300, 1e-300, -1e-300, 1.5, -1.5]);
        let mut bad = Vec::new();
        for &x in &xs {
            for &y in &ys {
                let (g, w) = (pow_1(x, y), x.powf(y));
                let ok = if w.is_finite() && w != 0.0 && g.is_finite() { ulps(g, w) <= 1 && g.signum() == w.signum() } else { same_class_and_value(g, w) };
                if !ok {
                    bad.push(format!("pow({x:e}, {y:e}) = {g:e}, glibc {w:e}"));
                }
            }
        }
        // NaN of either sign in x with y = 0, and x = 1 with NaN y
        assert_eq!(pow_1(-f64::NAN, 0.0), 1.0);
        assert_eq!(pow_1(1.0, -f64::NAN), 1.0);
        assert!(bad.is_empty(), "{}", bad.join("\n"));
    }

    #[test]
    fn exp_and_ln_special_cases_equal_glibc() {
        let mut xs = SPECIALS.to_vec();
        xs.extend([709.782712893384, 709.7827128933841, -708.3964185322641, -708.4, -744.0, -745.1332191019411, -745.1332191019412, -746.0, 710.0, -1e300, 1e300, 1e-300, 1e-20, -1e-20]);
        let mut bad = Vec::new();
        for &x in &xs {
            for (name, g, w) in [("exp", exp_1(x), x.exp()), ("ln", ln_1(x), x.ln())] {
                let ok = if w.is_finite() && w != 0.0 && g.is_finite() { ulps(g, w) <= 1 } else { same_class_and_value(g, w) };
                if !ok {
                    bad.push(format!("{name}({x:e}) = {g:e}, glibc {w:e}"));
                }
            }
        }
        assert!(bad.is_empty(), "{}", bad.join("\n"));
    }

    fn samples() -> usize {
        if cfg!(debug_assertions) {
            100_000
        } else {
            1_000_000
        }
    }

    /// Max ulp distance to glibc over `samples()` draws of `gen`.
    fn max_ulps(seed: u64, gen: impl Fn(&mut u64) -> (f64, f64), f: impl Fn(f64, f64) -> f64, g: impl Fn(f64, f64) -> f64) -> (u64, f64, f64, usize) {
        let mut s = seed;
        let (mut worst, mut wx, mut wy, mut over1) = (0, 0.0, 0.0, 0);
        for _ in 0..samples() {
            let (x, y) = gen(&mut s);
            let (a, b) = (f(x, y), g(x, y));
            assert_eq!(a.is_nan(), b.is_nan(), "{x:e} {y:e}: {a:e} vs {b:e}");
            let u = ulps(a, b);
            if u > 1 {
                over1 += 1;
            }
            if u > worst {
                (worst, wx, wy) = (u, x, y);
            }
        }
        (worst, wx, wy, over1)
    }

    #[test]
    fn random_accuracy_against_glibc() {
        let n = samples();
        // exp over its whole finite range, including gradual underflow
        let (e, ex, _, e1) = max_ulps(1, |s| (-745.0 + 1455.0 * rng(s), 0.0), |x, _| exp_1(x), |x, _| x.exp());
        let (es, esx, _, _) = max_ulps(2, |s| (-1.0 + 2.0 * rng(s), 0.0), |x, _| exp_1(x), |x, _| x.exp());
        // ln over every binade (log-uniform over the positive doubles, subnormals included)
        let (l, lx, _, l1) = max_ulps(3, |s| (f64::from_bits((rng(s) * 0x7fefffffffffffffu64 as f64) as u64), 0.0), |x, _| ln_1(x), |x, _| x.ln());
        let (ln1, ln1x, _, _) = max_ulps(4, |s| (0.5 + rng(s), 0.0), |x, _| ln_1(x), |x, _| x.ln());
        // pow: x log-uniform in [1e-300, 1e300], y such that |y ln x| ≤ 745 (every result
        // finite and non-zero or gradually underflowing: the hardest case for the exponent)
        let (p, px, py, p1) = max_ulps(
            5,
            |s| {
                let x = 10f64.powf(-300.0 + 600.0 * rng(s));
                let t = -745.0 + 1454.0 * rng(s);
                (x, t / x.ln())
            },
            pow_1,
            f64::powf,
        );
        // pow over the model's ranges: x in (0, 1e4], y in [-3, 3]
        let (pm, pmx, pmy, _) = max_ulps(6, |s| (1e4 * rng(s), -3.0 + 6.0 * rng(s)), pow_1, f64::powf);
        // negative x with integer y
        let (pn, pnx, pny, _) = max_ulps(7, |s| (-100.0 * rng(s), (-60.0 + 120.0 * rng(s)).round()), pow_1, f64::powf);
        eprintln!("vector kernels vs glibc, {n} samples each (max ulps; samples > 1 ulp):");
        eprintln!("  exp  x∈[-745,710]           {e} at {ex:e} ({e1})");
        eprintln!("  exp  x∈[-1,1]               {es} at {esx:e}");
        eprintln!("  ln   all positive doubles   {l} at {lx:e} ({l1})");
        eprintln!("  ln   x∈[0.5,1.5]            {ln1} at {ln1x:e}");
        eprintln!("  pow  |y ln x| ≤ 745         {p} at ({px:e}, {py:e}) ({p1})");
        eprintln!("  pow  x∈(0,1e4], y∈[-3,3]     {pm} at ({pmx:e}, {pmy:e})");
        eprintln!("  pow  x∈[-100,0), integer y  {pn} at ({pnx:e}, {pny:e})");
        assert!(e <= 2 && es <= 1 && l <= 1 && ln1 <= 1 && p <= 2 && pm <= 1 && pn <= 2);
    }

    #[test]
    fn widths_dispatch_and_positions_agree_bitwise() {
        let mut s = 11;
        let xs: Vec<f64> = (0..64).map(|i| if i % 9 == 0 { SPECIALS[i % 24] } else { 50.0 * rng(&mut s) }).collect();
        let ys: Vec<f64> = (0..64).map(|_| -4.0 + 8.0 * rng(&mut s)).collect();
        let x8: [f64; 8] = std::array::from_fn(|i| xs[i]);
        let y8: [f64; 8] = std::array::from_fn(|i| ys[i]);
        let (p8, e8, l8) = (pow(&x8, &y8), exp(&y8), ln(&x8));
        let (pp, ep, lp) = (portable::pow(&x8, &y8), portable::exp(&y8), portable::ln(&x8));
        for i in 0..8 {
            let p4 = pow(&[x8[i], 1.0, 2.0, 3.0], &[y8[i], 0.5, 0.5, 0.5])[0];
            let p1 = pow(&[x8[i]], &[y8[i]])[0];
            for v in [p4, p1, pp[i], pow_1(x8[i], y8[i])] {
                assert_eq!(v.to_bits(), p8[i].to_bits(), "pow lane {i}");
            }
            assert_eq!(ep[i].to_bits(), e8[i].to_bits());
            assert_eq!(exp(&[y8[i]])[0].to_bits(), e8[i].to_bits());
            assert_eq!(lp[i].to_bits(), l8[i].to_bits());
            assert_eq!(ln(&[x8[i], 7.0, 7.0, 7.0])[0].to_bits(), l8[i].to_bits());
        }
    }
}
