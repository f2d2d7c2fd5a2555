//! Wear as the fast loop produces it: the time-averaged volume rates of every interface and
//! whether they have settled ([`rates`]), and where on the pocket and land meshes the volume
//! goes ([`map`]). Both are observers of the fast loop; the laws that give the instantaneous
//! rates are contact laws ([`crate::contact::wear_law`]), and the outer loop
//! ([`crate::cosim`]) turns these rates into removed material.

pub mod map;
pub mod rates;
